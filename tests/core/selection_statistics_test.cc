// The held-out confirmation and the convergence trace on real evaluations (PlanLocal), checked
// against independent computations: EvaluateShard on the fresh indices, and separate plans
// stopped at every block boundary.
#include <numbers>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/candidates.h"
#include "core/planner.h"
#include "core/quality.h"

namespace tolgrasp {
namespace {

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

PlanSummary Plan(const JobModel& job, const ScheduleOptions& schedule) {
  LocalPlanOptions options;
  options.threads = 2;
  Result<LocalPlanOutput> out = PlanLocal(job, schedule, options);
  EXPECT_TRUE(out.ok()) << out.status().message();
  return out.ok() ? out->summary : PlanSummary{};
}

TEST(SelectionStatisticsTest, ConfirmedQIsEvaluateShardOnTheFreshIndices) {
  const JobModel job = RectangleJob(0.15);
  ScheduleOptions schedule = Rounds({20, 60}, 0.2);
  schedule.confirmation.perturbations = 150;
  schedule.confirmation.top = 3;
  const PlanSummary s = Plan(job, schedule);
  ASSERT_TRUE(s.confirmed);
  // The selection used [0, 80); the confirmation [80, 230): disjoint.
  EXPECT_EQ(s.perturbations_evaluated, 80u);
  EXPECT_EQ(s.confirmation_range.begin, 80u);
  EXPECT_EQ(s.confirmation_range.end, 230u);
  EXPECT_GE(s.confirmation_range.begin, s.perturbations_evaluated);
  ASSERT_EQ(s.confirmation.size(), 3u);
  EXPECT_EQ(s.confirmation[0].candidate, s.best);
  // Independently: g* and the runners-up evaluated on exactly [80, 230).
  for (const ConfirmationTally& t : s.confirmation) {
    const std::vector<std::uint32_t> one = {t.candidate};
    Result<ShardCounts> counts = EvaluateShard(job, {80, 230}, one, 1);
    ASSERT_TRUE(counts.ok());
    EXPECT_EQ(t.successes, counts->successes[0]) << t.candidate;
    EXPECT_EQ(t.trials, 150u);
  }
  EXPECT_EQ(s.q_star, s.confirmation[0].q);
  EXPECT_EQ(s.q_star_lower, ClopperPearsonLower(s.confirmation[0].successes, 150, 0.95));
  // The confirmed candidates are the top 3 by selection rank.
  for (const ConfirmationTally& t : s.confirmation) EXPECT_LE(s.rank[t.candidate], 3u);
  // And the selection's own estimate is what the plan without confirmation reports.
  ScheduleOptions unconfirmed = schedule;
  unconfirmed.confirmation.perturbations = 0;
  const PlanSummary u = Plan(job, unconfirmed);
  EXPECT_FALSE(u.confirmed);
  EXPECT_EQ(u.best, s.best);
  EXPECT_EQ(u.rank, s.rank);
  EXPECT_EQ(u.q_star, s.q_star_selection);
  EXPECT_EQ(u.q_star_lower, s.q_star_selection_lower);
}

TEST(SelectionStatisticsTest, TraceEqualsPlansStoppedAtEveryBlockBoundary) {
  const JobModel job = RectangleJob(0.2);
  constexpr std::uint64_t kBlock = 10, kBlocks = 8;
  ScheduleOptions schedule = Rounds({kBlock * kBlocks}, 0.1);
  schedule.trace = true;
  schedule.convergence.check_every = static_cast<std::uint32_t>(kBlock);
  const PlanSummary traced = Plan(job, schedule);
  ASSERT_EQ(traced.trace.size(), kBlocks);
  for (std::uint64_t b = 1; b <= kBlocks; ++b) {
    SCOPED_TRACE("block " + std::to_string(b));
    // An independent plan of N = b * block perturbations, without a trace.
    const PlanSummary plain = Plan(job, Rounds({b * kBlock}, 0.1));
    const TracePoint& p = traced.trace[b - 1];
    EXPECT_EQ(p.perturbations, b * kBlock);
    EXPECT_EQ(p.best, plain.best);
    EXPECT_EQ(p.q_star, plain.q_star);
    EXPECT_EQ(p.q_star_lower, plain.q_star_lower);
    EXPECT_EQ(p.active, job.candidates.size());
  }
  // The trace itself does not change the plan.
  const PlanSummary plain = Plan(job, Rounds({kBlock * kBlocks}, 0.1));
  EXPECT_EQ(traced.q, plain.q);
  EXPECT_EQ(traced.rank, plain.rank);
  // settled_at: the first block of the final run of the last g*.
  std::size_t first = kBlocks - 1;
  while (first > 0 && traced.trace[first - 1].best == traced.best) --first;
  EXPECT_EQ(traced.trace_settled_at, traced.trace[first].perturbations);
}

}  // namespace
}  // namespace tolgrasp
