// Synchronous collection is the local planner, distributed: the result of a job on any number
// of workers with any shard size is bit-identical to `tolgrasp plan` of the same job and seed
// (only wall time, threads, workers and the collection label may differ).
#include <future>

#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

// Adaptive, two rounds, so elimination between rounds is exercised across shards.
const std::vector<std::string> kJob = {
    ExamplePart("l_bracket"), "--rounds", "60,140", "--density", "4", "--seed", "7"};

std::string LocalResult(const TempDir& dir, const std::vector<std::string>& job,
                        const std::string& name) {
  std::vector<std::string> args = {"plan"};
  args.insert(args.end(), job.begin(), job.end());
  const std::string out = dir.File(name);
  args.insert(args.end(), {"--quiet", "--threads", "2", "--out", out});
  const CliResult plan = RunCli(args, dir);
  EXPECT_EQ(plan.exit_code, 0) << plan.err;
  return CanonicalResult(out);
}

std::string RemoteResult(const TempDir& dir, const Cluster& cluster,
                         const std::vector<std::string>& job, const std::vector<std::string>& extra,
                         const std::string& name) {
  std::vector<std::string> args = {"submit"};
  args.insert(args.end(), job.begin(), job.end());
  const std::string out = dir.File(name);
  args.insert(args.end(), {"-c", cluster.coordinator(), "--wait", "--quiet", "--out", out});
  args.insert(args.end(), extra.begin(), extra.end());
  const CliResult submit = RunCli(args, dir);
  EXPECT_EQ(submit.exit_code, 0) << submit.err << cluster.coordinator_log();
  return CanonicalResult(out);
}

class SyncEquivalence : public ::testing::TestWithParam<int> {};

TEST_P(SyncEquivalence, BitIdenticalToLocalForEveryShardSize) {
  TempDir dir;
  const std::string local = LocalResult(dir, kJob, "local.json");
  Cluster cluster(dir, GetParam(), 1);
  for (const char* shard_size : {"7", "64"}) {
    SCOPED_TRACE(std::string("shard size ") + shard_size);
    const std::string remote = RemoteResult(dir, cluster, kJob, {"--shard-size", shard_size},
                                            std::string("remote-") + shard_size + ".json");
    EXPECT_EQ(remote, local);
  }
  // And the automatic sharding.
  EXPECT_EQ(RemoteResult(dir, cluster, kJob, {}, "remote-auto.json"), local);
}

INSTANTIATE_TEST_SUITE_P(Workers, SyncEquivalence, ::testing::Values(1, 3),
                         [](const auto& param_info) {
                           return std::to_string(param_info.param) + "_workers";
                         });

TEST(SyncEquivalence, RawResultSaysSyncAndCountsWorkers) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  const std::string out = dir.File("r.json");
  const CliResult submit =
      RunCli({"submit", ExamplePart("l_bracket"), "--perturbations", "200", "-c",
              cluster.coordinator(), "--shard-size", "10", "--wait", "--quiet", "--out", out},
             dir);
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  Result<v1::PlanResult> result = ParseResultJson(ReadFile(out), out);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->collection(), "sync");
  EXPECT_GE(result->workers(), 1u);
  EXPECT_LE(result->workers(), 2u);
  ASSERT_EQ(result->perturbations_used_size(), 1);
  EXPECT_EQ(result->perturbations_used(0).begin(), 0u);
  EXPECT_EQ(result->perturbations_used(0).end(), 200u);
}

// Several clients at once: jobs share the workers (round-robin) and each still equals its
// local plan.
TEST(SyncEquivalence, ConcurrentJobsFromSeveralClientsEachMatchLocal) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  std::vector<std::vector<std::string>> jobs;
  for (const char* seed : {"1", "2", "3"}) {
    jobs.push_back({ExamplePart("t_bracket"), "--perturbations", "150", "--seed", seed});
  }
  std::vector<std::future<std::string>> remote;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    remote.push_back(std::async(std::launch::async, [&, i] {
      return RemoteResult(dir, cluster, jobs[i],
                          {"--shard-size", "5", "--client", "client-" + std::to_string(i)},
                          "concurrent-" + std::to_string(i) + ".json");
    }));
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::string local = LocalResult(dir, jobs[i], "local-" + std::to_string(i) + ".json");
    EXPECT_EQ(remote[i].get(), local) << "job " << i;
  }
  const CliResult list = RunCli({"jobs", "-c", cluster.coordinator()}, dir);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  for (const char* client : {"client-0", "client-1", "client-2"}) {
    EXPECT_NE(list.out.find(client), std::string::npos) << list.out;
  }
}

}  // namespace
}  // namespace tolgrasp::e2e
