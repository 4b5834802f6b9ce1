// sweep rows equal plans with the same flags; the tradeoff's eta_hat and Q_hat follow from
// the schedule on paper (keep everything: eta_hat = 1 and the full run's pick; keep one:
// eta_hat = (M_1 |G| + (N - M_1)) / (N |G|)).
#include <gtest/gtest.h>

#include "analysis/sweep.h"
#include "analysis/tradeoff.h"
#include "tests/analysis/study_test_util.h"

namespace tolgrasp::analysis {
namespace {

using testing::ExampleJob;

TEST(Sweep, RowsEqualPlansWithTheSameParameters) {
  const v1::JobSpec base = ExampleJob("l_bracket", 150);
  SweepOptions options;
  options.filters = {0.0, 0.09};
  options.densities = {1.5, 4};
  options.angles = {1, 5};
  options.sigma_scales = {0.5, 2};
  LocalJobRunner runner(2);
  Result<v1::SweepResult> r = RunSweep(base, options, runner);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->rows_size(), 16);
  int i = 0;
  for (double f : options.filters) {
    for (double d : options.densities) {
      for (std::uint32_t a : options.angles) {
        for (double s : options.sigma_scales) {
          const v1::SweepRow& row = r->rows(i++);
          SCOPED_TRACE(i);
          EXPECT_EQ(row.filter(), f);
          EXPECT_EQ(row.density(), d);
          EXPECT_EQ(row.angles(), a);
          EXPECT_EQ(row.sigma_scale(), s);
          v1::JobSpec job = base;
          job.mutable_candidates()->set_filter(f);
          job.mutable_candidates()->set_density(d);
          job.mutable_candidates()->set_angle_count(a);
          job.mutable_part()->mutable_tolerance()->set_scale(s);
          Result<v1::PlanResult> plan = PlanJobLocally(job, 1);
          ASSERT_TRUE(plan.ok());
          EXPECT_EQ(row.candidates(), static_cast<std::uint32_t>(plan->candidates_size()));
          EXPECT_EQ(row.q_star(), plan->q_star());
          EXPECT_EQ(row.q_star_lower(), plan->q_star_lower());
          EXPECT_EQ(row.best(), plan->best());
          EXPECT_EQ(row.evaluations(), plan->evaluations());
        }
      }
    }
  }
}

TEST(Sweep, ALargerToleranceScaleLowersQStarOnThisPart) {
  // Common random numbers make this a property of the part, not luck: the same draws, spread
  // four times wider, break more grasps.
  const v1::JobSpec base = ExampleJob("thin_rectangle", 300);
  SweepOptions options;
  options.sigma_scales = {0.5, 4};
  LocalJobRunner runner(2);
  Result<v1::SweepResult> r = RunSweep(base, options, runner);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GT(r->rows(0).q_star(), r->rows(1).q_star());
}

TEST(Sweep, BadListsNameTheField) {
  const v1::JobSpec base = ExampleJob("rectangle", 10);
  LocalJobRunner runner(1);
  SweepOptions options;
  options.densities = {1.5, 3, 1.5};
  Result<v1::SweepResult> r = RunSweep(base, options, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("density"), std::string::npos);
  options = SweepOptions();
  options.angles = {4};
  r = RunSweep(base, options, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("angle_count"), std::string::npos) << r.status().message();
  options = SweepOptions();
  options.sigma_scales = {-1};
  r = RunSweep(base, options, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("scale"), std::string::npos) << r.status().message();
}

TEST(Tradeoff, EtaAndQHatFollowFromTheScheduleOnPaper) {
  const v1::JobSpec base = ExampleJob("l_bracket", 200);
  Result<ResolvedJob> resolved = ResolveJob(base);
  ASSERT_TRUE(resolved.ok());
  const double g = static_cast<double>(resolved->model.candidates.size());
  TradeoffOptions options;
  options.first_rounds = {1, 10};
  options.keep_fractions = {1e-6, 1.0};  // keep one; keep all
  options.seeds = 2;
  LocalJobRunner runner(2);
  Result<v1::TradeoffResult> r = RunTradeoff(base, options, runner);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->cells_size(), 4);
  ASSERT_EQ(r->seeds_size(), 2);
  for (const v1::TradeoffCell& c : r->cells()) {
    SCOPED_TRACE(std::to_string(c.first_round()) + " " + std::to_string(c.keep_fraction()));
    const double m = c.first_round();
    if (c.keep_fraction() == 1.0) {
      EXPECT_DOUBLE_EQ(c.eta_hat_mean(), 1.0);
      EXPECT_EQ(c.q_hat_worst(), 1.0);
      for (int s = 0; s < c.picked_size(); ++s) EXPECT_EQ(c.picked(s), r->best_full(s));
    } else {
      EXPECT_DOUBLE_EQ(c.eta_hat_mean(), (m * g + (200 - m)) / (200 * g));
      EXPECT_LE(c.q_hat_worst(), c.q_hat_expected());
      EXPECT_LE(c.q_hat_expected(), 1.0);
    }
  }
  // The full runs are plans of their own.
  for (int s = 0; s < 2; ++s) {
    v1::JobSpec job = base;
    job.set_seed(r->seeds(s));
    Result<v1::PlanResult> plan = PlanJobLocally(job, 2);
    ASSERT_TRUE(plan.ok());
    EXPECT_EQ(r->q_star_full(s), plan->q_star());
  }
}

TEST(Tradeoff, BadOptionsNameTheField) {
  const v1::JobSpec base = ExampleJob("rectangle", 50);
  LocalJobRunner runner(1);
  TradeoffOptions options;
  options.first_rounds = {50};
  Result<v1::TradeoffResult> r = RunTradeoff(base, options, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("first_round"), std::string::npos);
  options = TradeoffOptions();
  options.keep_fractions = {0};
  r = RunTradeoff(base, options, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("keep_fraction"), std::string::npos);
  options = TradeoffOptions();
  options.seeds = 0;
  r = RunTradeoff(base, options, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("seeds"), std::string::npos);
}

}  // namespace
}  // namespace tolgrasp::analysis

namespace tolgrasp::analysis {
namespace {

TEST(Sweep, UnsweptDimensionsKeepTheJobsOwnValues) {
  v1::JobSpec base = ExampleJob("l_bracket", 150);
  base.mutable_candidates()->set_density(3);
  base.mutable_candidates()->clear_angle_count();
  for (double a : {-10.0, 0.0, 10.0}) base.mutable_candidates()->add_angles(a);
  base.mutable_part()->mutable_tolerance()->set_scale(2);
  LocalJobRunner runner(2);
  Result<v1::PlanResult> plan = PlanJobLocally(base, 2);
  ASSERT_TRUE(plan.ok());
  // No lists at all: one row, equal to the plan of the job.
  Result<v1::SweepResult> one = RunSweep(base, SweepOptions(), runner);
  ASSERT_TRUE(one.ok()) << one.status().message();
  ASSERT_EQ(one->rows_size(), 1);
  EXPECT_EQ(one->rows(0).q_star(), plan->q_star());
  EXPECT_EQ(one->rows(0).best(), plan->best());
  EXPECT_EQ(one->rows(0).candidates(), static_cast<std::uint32_t>(plan->candidates_size()));
  EXPECT_EQ(one->rows(0).density(), 3.0);
  EXPECT_EQ(one->rows(0).angles(), 3u);
  EXPECT_EQ(one->rows(0).sigma_scale(), 2.0);
  // Sweeping only the filter keeps the explicit angles, the density and the scale.
  SweepOptions filters;
  filters.filters = {0.0, 0.09};
  Result<v1::SweepResult> two = RunSweep(base, filters, runner);
  ASSERT_TRUE(two.ok()) << two.status().message();
  ASSERT_EQ(two->rows_size(), 2);
  EXPECT_EQ(two->rows(0).q_star(), plan->q_star());
  EXPECT_EQ(two->rows(0).evaluations(), plan->evaluations());
  EXPECT_EQ(two->rows(1).angles(), 3u);
}

TEST(Tradeoff, ThePickAfterOnePerturbationIsOneOfItsSuccessesAndQHatIsItsFullRunRatio) {
  // M_1 = 1, keep one: after perturbation 0 the schedule keeps one of the grasps that
  // succeeded on it (all tie at Q = 1). Checked against a separate one-perturbation plan and a
  // separate full run.
  const v1::JobSpec base = ExampleJob("z_bracket", 200);
  TradeoffOptions options;
  options.first_rounds = {1};
  options.keep_fractions = {1e-6};
  options.seeds = 2;
  LocalJobRunner runner(2);
  Result<v1::TradeoffResult> r = RunTradeoff(base, options, runner);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const v1::TradeoffCell& cell = r->cells(0);
  for (int s = 0; s < 2; ++s) {
    v1::JobSpec first = base;
    first.set_seed(r->seeds(s));
    first.set_perturbations(1);
    Result<v1::PlanResult> one = PlanJobLocally(first, 2);
    ASSERT_TRUE(one.ok());
    const std::uint32_t picked = cell.picked(s);
    EXPECT_EQ(one->candidates(static_cast<int>(picked)).successes(), one->candidates(static_cast<int>(one->best())).successes());
    v1::JobSpec full = base;
    full.set_seed(r->seeds(s));
    Result<v1::PlanResult> f = PlanJobLocally(full, 2);
    ASSERT_TRUE(f.ok());
    EXPECT_DOUBLE_EQ(cell.q_hat(s), f->candidates(static_cast<int>(picked)).q() / f->q_star());
  }
}

TEST(Tradeoff, RepeatedValuesAndTooManyPlansAreRefused) {
  const v1::JobSpec base = ExampleJob("rectangle", 50);
  LocalJobRunner runner(1);
  TradeoffOptions options;
  options.first_rounds = {2, 2};
  Result<v1::TradeoffResult> r = RunTradeoff(base, options, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("first_round"), std::string::npos);
  options = TradeoffOptions();
  options.seeds = 1000;
  options.keep_fractions = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  r = RunTradeoff(base, options, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kResourceExhausted);
}

}  // namespace
}  // namespace tolgrasp::analysis
