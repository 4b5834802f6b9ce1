// First-k-of-n collection (the paper's Section VI-F): n shards per round are dispatched, the
// first k to come back are reduced, the others are cancelled on the workers, and the result
// says which perturbation indices it rests on.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

TEST(FirstK, ReducesExactlyKShardsAndCancelsTheOthers) {
  TempDir dir;
  // 10 slots for 10 shards: every shard is in flight at once, so the n - k that lose the race
  // are running when the k-th comes back and must be cancelled on their workers.
  Cluster cluster(dir, 2, 1, {"--worker-slots", "5"});
  constexpr int kShards = 10, kFirst = 2;
  constexpr std::uint64_t kPerturbations = 1000, kShardSize = kPerturbations / kShards;
  const std::string out = dir.File("first-k.json");
  const CliResult submit = RunCli(
      {"submit", ExamplePart("l_bracket"), "--perturbations", std::to_string(kPerturbations),
       "--density", "10", "--angles", "9", "-c", cluster.coordinator(), "--mode", "first-k",
       "--shards", std::to_string(kShards), "--first", std::to_string(kFirst), "--wait",
       "--quiet", "--out", out},
      dir);
  ASSERT_EQ(submit.exit_code, 0) << submit.err << cluster.coordinator_log();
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

  // On the workers: every one of the n shards ended, k (plus any that finished before the
  // cancellation reached them) served, the rest cancelled.
  std::uint64_t served = 0, cancelled = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        served = cluster.TotalServed();
        cancelled = cluster.TotalCancelled();
        return served + cancelled == kShards;
      },
      10s))
      << "served " << served << ", cancelled " << cancelled;
  EXPECT_GE(served, static_cast<std::uint64_t>(kFirst));
  EXPECT_GE(cancelled, 1u) << "no shard was cancelled on a worker";
  for (const std::string& w : cluster.workers()) EXPECT_EQ(WorkerInfo(w).shards_in_flight(), 0u);
}

TEST(FirstK, AdaptiveRoundsEachUseKShards) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  const std::string out = dir.File("first-k-rounds.json");
  const CliResult submit =
      RunCli({"submit", ExamplePart("t_bracket"), "--rounds", "40,80", "-c", cluster.coordinator(),
              "--mode", "first-k", "--shards", "4", "--first", "1", "--wait", "--quiet", "--out",
              out},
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
