// Faults: a worker killed (SIGKILL) in the middle of a job leaves the job complete and
// bit-identical to the local plan; a worker that comes back is used again; a job whose shards
// can run nowhere fails with a clear reason after --max-attempts.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

// 36 M grasp evaluations (1800 candidates x 20000 perturbations): a second or two on two
// single-threaded workers, long enough to kill one of them part-way.
const std::vector<std::string> kLongJob = {
    ExamplePart("l_bracket"), "--perturbations", "20000", "--density", "20", "--angles", "15"};

TEST(FaultTolerance, WorkerKilledMidJobLeavesTheResultIdentical) {
  TempDir dir;
  ASSERT_EQ(PlanLocally(kLongJob, dir, dir.File("local.json")), 0);

  Cluster cluster(dir, 2, 1, {"--rpc-timeout", "20"});
  std::vector<std::string> submit = {"submit"};
  submit.insert(submit.end(), kLongJob.begin(), kLongJob.end());
  submit.insert(submit.end(), {"-c", cluster.coordinator(), "--shard-size", "200"});
  const CliResult submitted = RunCli(submit, dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);

  // 100 shards; kill worker 1 once a fifth of them are done.
  ASSERT_TRUE(WaitUntil([&] { return cluster.TotalServed() >= 20; }, 60s));
  cluster.KillWorker(1);
  ASSERT_LT(WorkerInfo(cluster.workers()[0]).shards_served(), 90u) << "killed too late";

  const CliResult watched = RunCli({"watch", job, "-c", cluster.coordinator(), "-q"}, dir);
  EXPECT_EQ(watched.exit_code, 0) << watched.out << watched.err << cluster.coordinator_log();
  const CliResult result = RunCli(
      {"result", job, "-c", cluster.coordinator(), "-q", "--out", dir.File("remote.json")}, dir);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(CanonicalResult(dir.File("remote.json")), CanonicalResult(dir.File("local.json")));

  const CliResult workers = RunCli({"workers", "-c", cluster.coordinator()}, dir);
  EXPECT_NE(workers.out.find("DOWN"), std::string::npos) << workers.out;
  // The shard the dead worker was computing was lost with it (not counted as an attempt of
  // the shard: that is --max-losses, not --max-attempts) and redone on the other.
  EXPECT_NE(cluster.coordinator_log().find("lost (1/10, not an attempt): " + cluster.workers()[1]),
            std::string::npos)
      << cluster.coordinator_log();
}

TEST(FaultTolerance, AStragglerGetsABackupCopyAndTheFirstCopyWins) {
  TempDir dir;
  ASSERT_EQ(PlanLocally(kLongJob, dir, dir.File("local.json")), 0);

  // The default deadline (120 s) is far beyond the test's bound: only a backup copy can
  // finish the job while worker 1 is frozen.
  Cluster cluster(dir, 2, 1);
  std::vector<std::string> submit = {"submit"};
  submit.insert(submit.end(), kLongJob.begin(), kLongJob.end());
  submit.insert(submit.end(), {"-c", cluster.coordinator(), "--shard-size", "400"});
  const CliResult submitted = RunCli(submit, dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);
  ASSERT_TRUE(WaitUntil(
      [&] {
        return cluster.TotalServed() >= 4 &&
               WorkerInfo(cluster.workers()[1]).shards_in_flight() == 1;
      },
      60s, 2ms));
  cluster.SignalWorker(1, SIGSTOP);  // its shard in flight becomes a straggler
  const CliResult watched =
      RunCli({"watch", job, "-c", cluster.coordinator(), "-q"}, dir, std::chrono::seconds(60));
  cluster.SignalWorker(1, SIGCONT);
  ASSERT_EQ(watched.exit_code, 0) << watched.err << cluster.coordinator_log();
  EXPECT_NE(cluster.coordinator_log().find(": backup copy on " + cluster.workers()[0]),
            std::string::npos)
      << cluster.coordinator_log();
  ASSERT_EQ(
      RunCli({"result", job, "-c", cluster.coordinator(), "-q", "--out", dir.File("remote.json")},
             dir)
          .exit_code,
      0);
  EXPECT_EQ(CanonicalResult(dir.File("remote.json")), CanonicalResult(dir.File("local.json")));
}

TEST(FaultTolerance, AWorkerThatComesBackIsUsedAgain) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  cluster.KillWorker(1);
  ASSERT_TRUE(WaitUntil(
      [&] {
        return RunCli({"workers", "-c", cluster.coordinator()}, dir).out.find("DOWN") !=
               std::string::npos;
      },
      10s, 100ms));
  cluster.RestartWorker(1);  // same address
  ASSERT_TRUE(WaitUntil(
      [&] {
        return RunCli({"workers", "-c", cluster.coordinator()}, dir).out.find("DOWN") ==
               std::string::npos;
      },
      10s, 100ms))
      << cluster.coordinator_log();
  const CliResult submit =
      RunCli({"submit", ExamplePart("l_bracket"), "--perturbations", "4000", "--density", "10",
              "-c", cluster.coordinator(), "--shard-size", "100", "--wait", "--quiet"},
             dir);
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  EXPECT_GT(WorkerInfo(cluster.workers()[1]).shards_served(), 0u) << cluster.coordinator_log();
}

TEST(FaultTolerance, JobFailsWithAClearReasonWhenEveryAttemptFails) {
  TempDir dir;
  // One worker whose calls always miss their deadline: 1 ms is shorter than any shard.
  Cluster cluster(dir, 1, 1, {"--rpc-timeout", "0.001", "--max-attempts", "2", "--no-backups"});
  const CliResult submit =
      RunCli({"submit", ExamplePart("l_bracket"), "--perturbations", "400", "--density", "10", "-c",
              cluster.coordinator(), "--shard-size", "400", "--wait", "--quiet"},
             dir);
  EXPECT_EQ(submit.exit_code, 1) << submit.err;
  EXPECT_NE(submit.err.find("FAILED"), std::string::npos) << submit.err;
  EXPECT_NE(submit.err.find("--max-attempts 2"), std::string::npos) << submit.err;
  EXPECT_NE(submit.err.find("DEADLINE_EXCEEDED"), std::string::npos) << submit.err;
}

}  // namespace
}  // namespace tolgrasp::e2e
