// Bandit schedules on a cluster (issue 9 section 6): a thompson, a lucb and a top-two job
// (full-run bounds, relative epsilon; lucb at the heuristic exploration rate) give a result
// bit-identical to `tolgrasp plan` of the same job and seed, for any shard size, and a
// first-k bandit job keeps the per-candidate invariants.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

std::vector<std::string> BanditJob(const char* schedule) {
  std::vector<std::string> job = {ExamplePart("l_bracket"), "--perturbations", "200", "--density",
                                  "4", "--seed", "7", "--schedule", schedule, "--batch", "6",
                                  "--block", "8", "--warmup", "3", "--epsilon", "0.05",
                                  "--confirm", "60"};
  // top-two runs the relative rule on the full run's Q (its own bounds and draws).
  if (std::string(schedule) == "top-two") {
    job.insert(job.end(), {"--bound", "full-run", "--epsilon-relative", "0.03", "--delta", "0.5"});
  }
  // lucb runs it at the heuristic exploration rate (bench/bandit.sh's best setting).
  if (std::string(schedule) == "lucb") {
    job.insert(job.end(), {"--bound", "full-run", "--epsilon-relative", "0.03",
                           "--delta", "0.2", "--exploration", "heuristic"});
  }
  return job;
}

std::string Plan(const TempDir& dir, const std::vector<std::string>& job, const std::string& name,
                 const std::vector<std::string>& how) {
  std::vector<std::string> args = how;
  args.insert(args.begin() + 1, job.begin(), job.end());
  const std::string out = dir.File(name);
  args.insert(args.end(), {"--quiet", "--out", out});
  const CliResult run = RunCli(args, dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return out;
}

TEST(BanditCluster, ThompsonLucbAndTopTwoAreBitIdenticalToLocal) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  for (const char* schedule : {"thompson", "lucb", "top-two"}) {
    SCOPED_TRACE(schedule);
    const std::vector<std::string> job = BanditJob(schedule);
    const std::string local_file =
        Plan(dir, job, std::string("local-") + schedule + ".json", {"plan", "--threads", "2"});
    Result<v1::PlanResult> local = ParseResultJson(ReadFile(local_file), local_file);
    ASSERT_TRUE(local.ok()) << local.status().message();
    // Not vacuous: several steps, unequal trials, fewer evaluations than the full run.
    EXPECT_EQ(local->bandit().schedule(), schedule);
    EXPECT_GT(local->bandit().steps(), 3u);
    EXPECT_LT(local->eta_hat(), 1.0);
    EXPECT_TRUE(local->confirmed());
    std::uint64_t min_trials = ~0ULL, max_trials = 0;
    for (const v1::CandidateResult& c : local->candidates()) {
      min_trials = std::min(min_trials, c.trials());
      max_trials = std::max(max_trials, c.trials());
    }
    EXPECT_LT(min_trials, max_trials);
    for (const char* shard_size : {"5", "0"}) {
      SCOPED_TRACE(std::string("shard size ") + shard_size);
      std::vector<std::string> submit = {"submit", "-c", cluster.coordinator(), "--wait"};
      if (std::string(shard_size) != "0") submit.insert(submit.end(), {"--shard-size", shard_size});
      const std::string remote = Plan(
          dir, job, std::string("remote-") + schedule + "-" + shard_size + ".json", submit);
      EXPECT_EQ(CanonicalResult(remote), CanonicalResult(local_file)) << cluster.coordinator_log();
    }
  }
}

TEST(BanditCluster, FirstKBanditKeepsTrialsWithinTheRangesItReduced) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  const std::string out =
      Plan(dir, BanditJob("thompson"), "first-k.json",
           {"submit", "-c", cluster.coordinator(), "--wait", "--mode", "first-k", "--shards", "4",
            "--first", "3"});
  Result<v1::PlanResult> result = ParseResultJson(ReadFile(out), out);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->collection(), "first-k");
  std::uint64_t trials = 0;
  for (const v1::CandidateResult& c : result->candidates()) {
    EXPECT_LE(c.trials(), 200u);
    EXPECT_GE(c.pulls(), 1u);
    trials += c.trials();
  }
  EXPECT_EQ(trials, result->evaluations());
  EXPECT_LT(result->evaluations(), 200u * static_cast<std::uint64_t>(result->candidates_size()));
}

}  // namespace
}  // namespace tolgrasp::e2e
