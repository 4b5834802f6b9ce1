#include "core/planner.h"

#include <atomic>
#include <numbers>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/candidates.h"

namespace tolgrasp {
namespace {

using ::testing::HasSubstr;

JobModel RectangleJob(double sigma) {
  Result<Part> part = MakePart("rect", {{0, 0}, {8, 0}, {8, 3}, {0, 3}}, Vec2(3.5, 1.6));
  EXPECT_TRUE(part.ok());
  JobModel job{std::move(part).value(), {}, {}, {}, 5};
  job.tolerance = ToleranceModel::Isotropic(4, sigma, sigma);
  job.gripper.width = DefaultGripperWidth(job.part.outline.Diameter());
  CandidateParams params;
  params.density = 3;
  params.angles = EvenAngles(3, 10 * std::numbers::pi / 180);
  Result<std::vector<Grasp>> candidates = GenerateCandidates(job.part, params);
  EXPECT_TRUE(candidates.ok());
  job.candidates = std::move(candidates).value();
  return job;
}

ScheduleOptions Rounds(std::vector<std::uint64_t> m, double keep) {
  ScheduleOptions s;
  s.perturbations_per_round = std::move(m);
  s.keep_fraction = keep;
  return s;
}

TEST(PlannerTest, PlanMatchesDrivingTheScheduleByHand) {
  const JobModel job = RectangleJob(0.05);
  const ScheduleOptions schedule = Rounds({10, 30}, 0.25);
  Result<LocalPlanOutput> out = PlanLocal(job, schedule, {});
  ASSERT_TRUE(out.ok()) << out.status().message();
  AdaptivePlan plan(job.candidates.size(), schedule);
  while (!plan.done()) {
    const WorkUnit unit = plan.Next();
    Result<ShardCounts> counts = EvaluateShard(job, unit.range, unit.active, 1);
    ASSERT_TRUE(counts.ok());
    plan.Complete(*counts);
  }
  const PlanSummary expected = plan.Summarize();
  const PlanSummary& s = out->summary;
  EXPECT_EQ(s.q, expected.q);
  EXPECT_EQ(s.rank, expected.rank);
  EXPECT_EQ(s.best, expected.best);
  EXPECT_EQ(s.evaluations, expected.evaluations);
  EXPECT_GT(s.q_star, 0.0);  // a rectangle has good grasps
  EXPECT_GE(out->wall_time_seconds, 0.0);
  const std::size_t kept = (job.candidates.size() + 3) / 4;
  EXPECT_EQ(s.evaluations, 10 * job.candidates.size() + 30 * kept);
}

TEST(PlannerTest, ZeroToleranceGivesQZeroOrOne) {
  const JobModel job = RectangleJob(0.0);
  Result<LocalPlanOutput> out = PlanLocal(job, Rounds({12}, 1.0), {2, nullptr, {}});
  ASSERT_TRUE(out.ok());
  int ones = 0;
  for (double q : out->summary.q) {
    EXPECT_TRUE(q == 0.0 || q == 1.0) << q;
    ones += q == 1.0;
  }
  EXPECT_GT(ones, 0);
  EXPECT_EQ(out->summary.q_star, 1.0);
  EXPECT_EQ(out->summary.perturbations_rejected, 0u);
}

TEST(PlannerTest, ProgressRunsOnTheCallersThreadAndIncreases) {
  const JobModel job = RectangleJob(0.05);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<PlanProgress> seen;
  LocalPlanOptions options;
  options.threads = 3;
  options.progress = [&](const PlanProgress& p) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    seen.push_back(p);
  };
  Result<LocalPlanOutput> out = PlanLocal(job, Rounds({20, 20}, 0.5), options);
  ASSERT_TRUE(out.ok());
  ASSERT_GE(seen.size(), 3u);
  for (std::size_t i = 1; i < seen.size(); ++i) {
    EXPECT_GE(seen[i].perturbations_done, seen[i - 1].perturbations_done);
    EXPECT_EQ(seen[i].perturbations_total, 40u);
  }
  EXPECT_EQ(seen.back().perturbations_done, 40u);
  EXPECT_EQ(seen.back().round, 1u);
  EXPECT_EQ(seen.back().active, (job.candidates.size() + 1) / 2);
}

TEST(PlannerTest, CancellationIsReported) {
  const JobModel job = RectangleJob(0.05);
  std::atomic<bool> cancel{false};
  LocalPlanOptions options;
  options.cancel = &cancel;
  options.progress = [&](const PlanProgress& p) {
    if (p.perturbations_done > 0) cancel = true;
  };
  Result<LocalPlanOutput> out = PlanLocal(job, Rounds({100000}, 1.0), options);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().message(), "cancelled");
}

TEST(PlannerTest, BadInputsAreNamed) {
  JobModel job = RectangleJob(0.05);
  EXPECT_THAT(PlanLocal(job, Rounds({}, 1.0), {}).status().message(),
              HasSubstr("perturbations_per_round"));
  EXPECT_THAT(PlanLocal(job, Rounds({5}, 1.0), {0, nullptr, {}}).status().message(),
              HasSubstr("threads: must be >= 1, got 0"));
  job.candidates.clear();
  EXPECT_THAT(PlanLocal(job, Rounds({5}, 1.0), {}).status().message(), HasSubstr("candidates"));
}

}  // namespace
}  // namespace tolgrasp
