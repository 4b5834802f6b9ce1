// Persistence: a coordinator killed (SIGKILL) in the middle of a job and restarted on the same
// database finishes the job without evaluating again the shards it had stored, gives the same
// result as the local plan, and still serves the results of jobs finished before the crash.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

// 36 M grasp evaluations in 100 shards: a second or two on two single-threaded workers.
const std::vector<std::string> kLongJob = {
    ExamplePart("l_bracket"), "--perturbations", "20000", "--density", "20", "--angles", "15"};
constexpr std::uint64_t kShardSize = 200;
constexpr std::uint64_t kShards = 20000 / kShardSize;

TEST(CoordinatorRestart, ResumesFromTheDatabaseWithoutRedoingShards) {
  TempDir dir;
  ASSERT_EQ(PlanLocally(kLongJob, dir, dir.File("local.json")), 0);

  // Backups off: every shard a worker serves is then either stored or lost in the crash.
  Cluster cluster(dir, 2, 1, {"--no-backups"});
  // A short job that finishes before the crash.
  const CliResult small =
      RunCli({"submit", ExamplePart("t_bracket"), "--perturbations", "100", "-c",
              cluster.coordinator(), "--wait", "--quiet", "--out", dir.File("small-before.json")},
             dir);
  ASSERT_EQ(small.exit_code, 0) << small.err;
  const std::uint64_t served_by_small = cluster.TotalServed();
  const CliResult listed = RunCli({"jobs", "-c", cluster.coordinator()}, dir);
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const std::string small_id = listed.out.substr(listed.out.find('\n') + 1, 36);  // random id

  std::vector<std::string> submit = {"submit"};
  submit.insert(submit.end(), kLongJob.begin(), kLongJob.end());
  submit.insert(submit.end(),
                {"-c", cluster.coordinator(), "--shard-size", std::to_string(kShardSize)});
  const CliResult submitted = RunCli(submit, dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);

  ASSERT_TRUE(WaitUntil([&] { return cluster.TotalServed() >= served_by_small + 20; }, 60s));
  cluster.KillCoordinator();
  // The two shards in flight see their call cancelled; let the counters settle.
  std::uint64_t before = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        for (const std::string& w : cluster.workers()) {
          if (WorkerInfo(w).shards_in_flight() != 0) return false;
        }
        return true;
      },
      10s));
  before = cluster.TotalServed() - served_by_small;
  ASSERT_GE(before, 20u);
  ASSERT_LT(before, kShards) << "the job finished before the coordinator was killed";

  cluster.StartCoordinator();  // same --db
  const CliResult watched = RunCli({"watch", job, "-c", cluster.coordinator(), "-q"}, dir);
  ASSERT_EQ(watched.exit_code, 0) << watched.out << watched.err << cluster.coordinator_log();
  ASSERT_EQ(
      RunCli({"result", job, "-c", cluster.coordinator(), "-q", "--out", dir.File("remote.json")},
             dir)
          .exit_code,
      0);
  EXPECT_EQ(CanonicalResult(dir.File("remote.json")), CanonicalResult(dir.File("local.json")));

  // Shards served after the restart: at most the ones not stored before the crash. Every
  // shard served before it was stored except, at most, the calls in flight when it died
  // (two workers, one slot each).
  const std::uint64_t after = cluster.TotalServed() - served_by_small - before;
  EXPECT_LE(after, kShards - before + 2) << "before " << before;
  EXPECT_LT(after, kShards) << "the restarted coordinator redid the whole job";
  EXPECT_NE(cluster.coordinator_log().find("replayed from the database"), std::string::npos);

  // The job finished before the crash is still served, unchanged.
  ASSERT_EQ(RunCli({"jobs", "-c", cluster.coordinator()}, dir).exit_code, 0);
  const CliResult old = RunCli({"result", small_id, "-c", cluster.coordinator(), "-q", "--out",
                                dir.File("small-after.json")},
                               dir);
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_EQ(ReadFile(dir.File("small-after.json")), ReadFile(dir.File("small-before.json")));
}

TEST(CoordinatorRestart, FirstKJobResumesWithTheShardsItHadReduced) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  // Two rounds of 40 shards (500 and 1000 perturbations), 30 reduced per round.
  const CliResult submitted =
      RunCli({"submit", ExamplePart("l_bracket"), "--rounds", "20000,40000", "--density", "20",
              "--angles", "15", "-c", cluster.coordinator(), "--mode", "first-k", "--shards", "40",
              "--first", "30"},
             dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);
  // Past round 1's 30 shards, into round 2.
  ASSERT_TRUE(WaitUntil([&] { return cluster.TotalServed() >= 45; }, 60s));
  cluster.KillCoordinator();
  cluster.StartCoordinator();
  const CliResult watched = RunCli({"watch", job, "-c", cluster.coordinator(), "-q"}, dir);
  ASSERT_EQ(watched.exit_code, 0) << watched.err << cluster.coordinator_log();
  const std::string out = dir.File("first-k.json");
  ASSERT_EQ(RunCli({"result", job, "-c", cluster.coordinator(), "-q", "--out", out}, dir).exit_code,
            0);
  Result<v1::PlanResult> result = ParseResultJson(ReadFile(out), out);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->perturbations_evaluated(), 30u * 500u + 30u * 1000u);
  std::uint64_t used = 0;
  for (const v1::IndexRange& r : result->perturbations_used()) used += r.end() - r.begin();
  EXPECT_EQ(used, 30u * 500u + 30u * 1000u);
  EXPECT_NE(cluster.coordinator_log().find("replayed from the database"), std::string::npos)
      << cluster.coordinator_log();
}

TEST(CoordinatorRestart, RestartedCoordinatorKeepsCancelledAndUnknownJobsApart) {
  TempDir dir;
  Cluster cluster(dir, 1, 1);
  std::vector<std::string> submit = {"submit"};
  submit.insert(submit.end(), kLongJob.begin(), kLongJob.end());
  submit.insert(submit.end(), {"-c", cluster.coordinator()});
  const CliResult submitted = RunCli(submit, dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);
  const CliResult cancelled = RunCli({"cancel", job, "-c", cluster.coordinator()}, dir);
  ASSERT_EQ(cancelled.exit_code, 0) << cancelled.err;
  EXPECT_NE(cancelled.out.find("CANCELLED"), std::string::npos);

  cluster.KillCoordinator();
  cluster.StartCoordinator();
  const CliResult result = RunCli({"result", job, "-c", cluster.coordinator(), "-q"}, dir);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("cancelled"), std::string::npos) << result.err;
  const CliResult unknown = RunCli({"result", "job-999999", "-c", cluster.coordinator()}, dir);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("job_id"), std::string::npos) << unknown.err;
}

}  // namespace
}  // namespace tolgrasp::e2e
