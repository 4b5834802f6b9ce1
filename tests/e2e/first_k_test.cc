// First-k-of-n collection (the paper's Section VI-F): n shards per round are dispatched, the
// first k to come back are reduced, the others are cancelled on the workers, and the result
// says which perturbation indices it rests on.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

TEST(FirstK, ReducesExactlyKShardsAndCancelsTheOthers) {
  TempDir dir;
  // 10 slots for 10 shards: every shard is in flight at once. Worker 1 is then frozen
  // (SIGSTOP), so the first k = 2 can only come from worker 0 and worker 1's five shards are
  // certainly still running when the coordinator cancels them; once it continues, it sees the
  // cancellation and stops them.
  Cluster cluster(dir, 2, 1, {"--worker-slots", "5"});
  constexpr int kShards = 10, kFirst = 2;
  constexpr std::uint64_t kPerturbations = 20000, kShardSize = kPerturbations / kShards;
  const CliResult submit =
      RunCli({"submit", ExamplePart("l_bracket"), "--perturbations", std::to_string(kPerturbations),
              "--density", "20", "--angles", "15", "-c", cluster.coordinator(), "--mode", "first-k",
              "--shards", std::to_string(kShards), "--first", std::to_string(kFirst)},
             dir);
  ASSERT_EQ(submit.exit_code, 0) << submit.err << cluster.coordinator_log();
  const std::string job = Trim(submit.out);
  ASSERT_TRUE(WaitUntil(
      [&] {
        return WorkerInfo(cluster.workers()[0]).shards_in_flight() == 5 &&
               WorkerInfo(cluster.workers()[1]).shards_in_flight() == 5;
      },
      20s, 2ms))
      << cluster.coordinator_log();
  cluster.SignalWorker(1, SIGSTOP);
  const CliResult watched = RunCli({"watch", job, "-c", cluster.coordinator(), "-q"}, dir);
  cluster.SignalWorker(1, SIGCONT);
  ASSERT_EQ(watched.exit_code, 0) << watched.err << cluster.coordinator_log();

  const std::string out = dir.File("first-k.json");
  ASSERT_EQ(RunCli({"result", job, "-c", cluster.coordinator(), "-q", "--out", out}, dir).exit_code,
            0);
  Result<v1::PlanResult> result = ParseResultJson(ReadFile(out), out);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->collection(), "first-k");
  // counts.evaluated is the sum over the k reduced shards ...
  EXPECT_EQ(result->perturbations_evaluated(), kFirst * kShardSize);
  // ... and perturbations_used lists exactly those indices: whole shards of the even split.
  std::uint64_t used = 0;
  for (const v1::IndexRange& r : result->perturbations_used()) {
    EXPECT_EQ(r.begin() % kShardSize, 0u) << r.begin();
    EXPECT_EQ(r.end() % kShardSize, 0u) << r.end();
    EXPECT_LE(r.end(), kPerturbations);
    used += r.end() - r.begin();
  }
  EXPECT_EQ(used, kFirst * kShardSize);
  for (const v1::CandidateResult& c : result->candidates()) {
    EXPECT_EQ(c.trials(), kFirst * kShardSize);
  }

  // On the workers: all n shards ended; worker 1 cancelled all five of its own, worker 0
  // served at least the k reduced ones (its other three raced the cancellation).
  ASSERT_TRUE(WaitUntil(
      [&] {
        return WorkerInfo(cluster.workers()[0]).shards_in_flight() == 0 &&
               WorkerInfo(cluster.workers()[1]).shards_in_flight() == 0;
      },
      20s));
  const v1::InfoResponse w0 = WorkerInfo(cluster.workers()[0]);
  const v1::InfoResponse w1 = WorkerInfo(cluster.workers()[1]);
  EXPECT_EQ(w1.shards_cancelled(), 5u);
  EXPECT_EQ(w1.shards_served(), 0u);
  EXPECT_GE(w0.shards_served(), static_cast<std::uint64_t>(kFirst));
  EXPECT_EQ(w0.shards_served() + w0.shards_cancelled(), 5u);
}

TEST(FirstK, AdaptiveRoundsEachUseKShards) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  const std::string out = dir.File("first-k-rounds.json");
  const CliResult submit = RunCli(
      {"submit", ExamplePart("t_bracket"), "--rounds", "40,80", "-c", cluster.coordinator(),
       "--mode", "first-k", "--shards", "4", "--first", "1", "--wait", "--quiet", "--out", out},
      dir);
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  Result<v1::PlanResult> result = ParseResultJson(ReadFile(out), out);
  ASSERT_TRUE(result.ok());
  // Round 1: 1 of 4 shards of 10; round 2: 1 of 4 shards of 20.
  EXPECT_EQ(result->perturbations_evaluated(), 10u + 20u);
  std::uint64_t used = 0;
  for (const v1::IndexRange& r : result->perturbations_used()) used += r.end() - r.begin();
  EXPECT_EQ(used, 30u);
}

}  // namespace
}  // namespace tolgrasp::e2e
