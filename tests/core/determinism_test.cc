// The property the distributed system rests on (MECHANICS.md section 7): a synchronous job
// gives a bit-identical PlanSummary on 1, 2 or 7 threads, and when every unit of the schedule
// is cut into shards of random sizes evaluated separately (in any order) and their counts
// added -- which is what the coordinator does with workers.
#include <algorithm>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/adaptive_plan.h"
#include "core/candidates.h"
#include "core/planner.h"
#include "core/shard.h"

namespace tolgrasp {
namespace {

// A non-convex bracket: a U-channel with a lip, its centre of mass in the slot.
JobModel BracketJob() {
  Result<Part> part = MakePart(
      "bracket", {{0, 0}, {10, 0}, {10, 6}, {8.5, 6}, {8.5, 1.5}, {1.5, 1.5}, {1.5, 5}, {3, 5},
                  {3, 6.2}, {0, 6.2}},
      Vec2(4.6, 2.4));
  EXPECT_TRUE(part.ok()) << part.status().message();
  JobModel job{std::move(part).value(), {}, {}, {}, 0x5eed5eedULL};
  job.tolerance = ToleranceModel::Isotropic(job.part.outline.size(), 0.35, 0.6);
  job.gripper.width = DefaultGripperWidth(job.part.outline.Diameter());
  job.gripper.mu = 0.7;
  CandidateParams params;
  params.density = 2;
  params.angles = EvenAngles(5, 15 * std::numbers::pi / 180);
  Result<std::vector<Grasp>> candidates = GenerateCandidates(job.part, params);
  EXPECT_TRUE(candidates.ok());
  job.candidates = std::move(candidates).value();
  return job;
}

ScheduleOptions TwoRounds() {
  ScheduleOptions s;
  s.perturbations_per_round = {30, 170};
  s.keep_fraction = 0.2;
  s.tie_seed = 77;
  return s;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

void ExpectIdentical(const PlanSummary& a, const PlanSummary& b) {
  ASSERT_EQ(a.tallies.size(), b.tallies.size());
  for (std::size_t i = 0; i < a.tallies.size(); ++i) {
    EXPECT_EQ(a.tallies[i].successes, b.tallies[i].successes) << i;
    EXPECT_EQ(a.tallies[i].trials, b.tallies[i].trials) << i;
    EXPECT_EQ(a.tallies[i].eliminated_round, b.tallies[i].eliminated_round) << i;
    EXPECT_TRUE(SameBits(a.q[i], b.q[i])) << i;
    EXPECT_TRUE(SameBits(a.q_lower[i], b.q_lower[i])) << i;
  }
  EXPECT_EQ(a.rank, b.rank);
  EXPECT_EQ(a.best, b.best);
  EXPECT_TRUE(SameBits(a.q_star, b.q_star));
  EXPECT_TRUE(SameBits(a.q_star_lower, b.q_star_lower));
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.perturbations_evaluated, b.perturbations_evaluated);
  EXPECT_EQ(a.perturbations_rejected, b.perturbations_rejected);
  EXPECT_TRUE(SameBits(a.eta_hat, b.eta_hat));
  EXPECT_EQ(a.rounds, b.rounds);
  EXPECT_EQ(a.converged_early, b.converged_early);
}

// Drives the plan as a coordinator would: every unit cut into shards of random sizes,
// evaluated in a random order, counts added.
PlanSummary Sharded(const JobModel& job, const ScheduleOptions& schedule, std::uint64_t rng_seed) {
  std::mt19937_64 rng(rng_seed);
  AdaptivePlan plan(job.candidates.size(), schedule);
  while (!plan.done()) {
    const WorkUnit unit = plan.Next();
    std::vector<IndexRange> shards;
    for (std::uint64_t b = unit.range.begin; b < unit.range.end;) {
      const std::uint64_t size = std::uniform_int_distribution<std::uint64_t>(1, 9)(rng);
      const std::uint64_t e = std::min(unit.range.end, b + size);
      shards.push_back({b, e});
      b = e;
    }
    std::shuffle(shards.begin(), shards.end(), rng);
    ShardCounts total;
    for (const IndexRange& r : shards) {
      Result<ShardCounts> counts = EvaluateShard(job, r, unit.active, 1);
      EXPECT_TRUE(counts.ok());
      total.Add(*counts);
    }
    plan.Complete(total);
  }
  return plan.Summarize();
}

TEST(DeterminismTest, SameSummaryOnAnyThreadCountAndSharding) {
  const JobModel job = BracketJob();
  ASSERT_GT(job.candidates.size(), 50u);
  const ScheduleOptions schedule = TwoRounds();
  Result<LocalPlanOutput> one = PlanLocal(job, schedule, {1, nullptr, {}});
  ASSERT_TRUE(one.ok()) << one.status().message();
  // Not vacuous: a good but imperfect best grasp, a cut, and rejected perturbations.
  EXPECT_GT(one->summary.q_star, 0.5);
  EXPECT_LT(one->summary.q_star, 1.0);
  EXPECT_LT(one->summary.eta_hat, 1.0);
  EXPECT_GT(one->summary.perturbations_rejected, 0u);
  for (int threads : {2, 7}) {
    Result<LocalPlanOutput> many = PlanLocal(job, schedule, {threads, nullptr, {}});
    ASSERT_TRUE(many.ok());
    ExpectIdentical(one->summary, many->summary);
  }
  ExpectIdentical(one->summary, Sharded(job, schedule, 1));
  ExpectIdentical(one->summary, Sharded(job, schedule, 2));
}

TEST(DeterminismTest, ConvergenceStopIsShardIndependent) {
  const JobModel job = BracketJob();
  ScheduleOptions schedule = TwoRounds();
  schedule.perturbations_per_round = {10, 200};
  schedule.convergence.enabled = true;
  schedule.convergence.check_every = 5;
  schedule.convergence.window = 20;
  schedule.convergence.tolerance = 0.05;
  Result<LocalPlanOutput> one = PlanLocal(job, schedule, {1, nullptr, {}});
  ASSERT_TRUE(one.ok());
  EXPECT_TRUE(one->summary.converged_early);  // the stop is exercised
  Result<LocalPlanOutput> seven = PlanLocal(job, schedule, {7, nullptr, {}});
  ASSERT_TRUE(seven.ok());
  ExpectIdentical(one->summary, seven->summary);
  ExpectIdentical(one->summary, Sharded(job, schedule, 3));
}

TEST(DeterminismTest, ZeroToleranceGivesQZeroOrOneForEveryCandidate) {
  JobModel job = BracketJob();
  job.tolerance = ToleranceModel::Isotropic(job.part.outline.size(), 0, 0);
  ScheduleOptions schedule;
  schedule.perturbations_per_round = {6};
  Result<LocalPlanOutput> out = PlanLocal(job, schedule, {2, nullptr, {}});
  ASSERT_TRUE(out.ok());
  for (double q : out->summary.q) EXPECT_TRUE(q == 0.0 || q == 1.0) << q;
}

}  // namespace
}  // namespace tolgrasp
