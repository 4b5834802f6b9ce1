#include "core/planner.h"

#include <atomic>
#include <numbers>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/candidates.h"
#include "core/perturbation.h"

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

// Valid evaluations are counted by hand: sample every perturbation of the selection and of the
// confirmation, and multiply the non-rejected ones in each round by that round's active count
// (a candidate is active in round m if it was never eliminated or eliminated after round >= m).
// sigma 1.5 on an 8 x 3 rectangle rejects a large share of the samples.
TEST(PlannerTest, ValidEvaluationsMatchAHandCountUnderManyRejections) {
  const JobModel job = RectangleJob(1.5);
  ScheduleOptions schedule = Rounds({40, 60, 100}, 0.3);
  schedule.confirmation.perturbations = 80;
  schedule.confirmation.top = 3;
  Result<LocalPlanOutput> out = PlanLocal(job, schedule, {});
  ASSERT_TRUE(out.ok()) << out.status().message();
  const PlanSummary& s = out->summary;

  const PerturbationSampler sampler(job.part, job.tolerance, job.seed);
  PerturbedPart part;
  auto valid_in = [&](std::uint64_t begin, std::uint64_t end) {
    std::uint64_t valid = 0;
    for (std::uint64_t k = begin; k < end; ++k) {
      valid += sampler.Sample(k, &part) == PerturbationStatus::kValid ? 1u : 0u;
    }
    return valid;
  };
  std::uint64_t expected = 0, all = 0, rejected = 0, begin = 0;
  for (std::size_t m = 0; m < schedule.perturbations_per_round.size(); ++m) {
    const std::uint64_t end = begin + schedule.perturbations_per_round[m];
    std::uint64_t active = 0;
    for (const CandidateTally& t : s.tallies) {
      active += (t.eliminated_round < 0 || t.eliminated_round >= static_cast<int>(m)) ? 1u : 0u;
    }
    const std::uint64_t valid = valid_in(begin, end);
    expected += valid * active;
    all += (end - begin) * active;
    rejected += (end - begin) - valid;
    begin = end;
  }
  EXPECT_GT(rejected, s.perturbations_evaluated / 5) << "the test needs many rejections";
  EXPECT_EQ(s.perturbations_rejected, rejected);
  EXPECT_EQ(s.evaluations, all);
  EXPECT_EQ(s.valid_evaluations, expected);
  EXPECT_LT(s.valid_evaluations, s.evaluations);

  ASSERT_TRUE(s.confirmed);
  const std::uint64_t n = begin;
  const std::uint64_t confirmed_valid = valid_in(n, n + schedule.confirmation.perturbations);
  EXPECT_EQ(s.confirmation_perturbations_rejected,
            schedule.confirmation.perturbations - confirmed_valid);
  EXPECT_EQ(s.confirmation_valid_evaluations, confirmed_valid * 3);
  EXPECT_EQ(s.confirmation_evaluations, schedule.confirmation.perturbations * 3);
}

// Zero tolerance rejects nothing: every evaluation is valid.
TEST(PlannerTest, ValidEvaluationsEqualEvaluationsWithoutRejections) {
  const JobModel job = RectangleJob(0.0);
  Result<LocalPlanOutput> out = PlanLocal(job, Rounds({10, 20}, 0.5), {});
  ASSERT_TRUE(out.ok()) << out.status().message();
  EXPECT_EQ(out->summary.perturbations_rejected, 0u);
  EXPECT_EQ(out->summary.valid_evaluations, out->summary.evaluations);
}

}  // namespace
}  // namespace tolgrasp
