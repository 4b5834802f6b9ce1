// compare's numbers equal separate plans: the robust best is `plan`'s g* and Q*, the nominal
// best is the zero-tolerance plan's g*, and its Q under tolerance is that candidate's Q in the
// toleranced plan (same perturbations). The tied set is every grasp that closes nominally.
#include "analysis/compare.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/analysis/study_test_util.h"

namespace tolgrasp::analysis {
namespace {

using testing::ExampleJob;

TEST(Compare, NumbersEqualSeparatePlanRuns) {
  for (const char* part : {"rectangle", "l_bracket", "u_channel", "three_vertex"}) {
    SCOPED_TRACE(part);
    const v1::JobSpec base = ExampleJob(part, 300);
    LocalJobRunner runner(2);
    Result<CompareOutput> out = RunCompare(base, runner);
    ASSERT_TRUE(out.ok()) << out.status().message();
    const v1::CompareResult& r = out->result;

    // Separate plans: the toleranced part, and the nominal part with zero tolerance.
    Result<v1::PlanResult> robust = PlanJobLocally(base, 2);
    v1::JobSpec nominal_spec = base;
    nominal_spec.mutable_part()->mutable_tolerance()->Clear();
    nominal_spec.mutable_part()->mutable_tolerance()->set_preset(v1::Tolerance::PRESET_NONE);
    nominal_spec.set_perturbations(7);  // any N: every perturbation is the nominal part
    Result<v1::PlanResult> nominal = PlanJobLocally(nominal_spec, 2);
    ASSERT_TRUE(robust.ok() && nominal.ok());

    EXPECT_EQ(r.robust_best().index(), robust->best());
    EXPECT_EQ(r.robust_best().q(), robust->q_star());
    EXPECT_EQ(r.nominal_best().index(), nominal->best());
    EXPECT_EQ(r.nominal_best().q(), robust->candidates(static_cast<int>(nominal->best())).q());
    EXPECT_EQ(r.nominal_q(), nominal->q_star());
    EXPECT_DOUBLE_EQ(r.drop(), 1.0 - r.nominal_best().q() / r.robust_best().q());

    std::vector<double> tied_q;
    for (const v1::CandidateResult& c : nominal->candidates()) {
      if (c.q() == nominal->q_star()) tied_q.push_back(robust->candidates(static_cast<int>(c.pose().index())).q());
    }
    ASSERT_EQ(r.tied(), tied_q.size());
    EXPECT_EQ(r.tied_worst_q(), *std::min_element(tied_q.begin(), tied_q.end()));
    EXPECT_LE(r.tied_worst_q(), r.tied_median_q());
    EXPECT_LE(r.tied_median_q(), r.robust_best().q());
    EXPECT_GE(r.drop(), 0.0);
    EXPECT_EQ(r.nominal_best_is_robust_best(), nominal->best() == robust->best());
  }
}

TEST(Compare, AZeroTolerancePartHasNoDrop) {
  v1::JobSpec base = ExampleJob("rectangle", 20);
  base.mutable_part()->mutable_tolerance()->Clear();
  base.mutable_part()->mutable_tolerance()->set_preset(v1::Tolerance::PRESET_NONE);
  LocalJobRunner runner(2);
  Result<CompareOutput> out = RunCompare(base, runner);
  ASSERT_TRUE(out.ok()) << out.status().message();
  EXPECT_EQ(out->result.drop(), 0.0);
  EXPECT_EQ(out->result.tied_worst_q(), out->result.robust_best().q());
  EXPECT_EQ(out->result.tied_robust_best_fraction(), 1.0);
}

}  // namespace
}  // namespace tolgrasp::analysis

namespace tolgrasp::analysis {
namespace {

TEST(Compare, TheNominalPartKeepsTheCentreOfMassRule) {
  // C of the file is far off the centroid; with com_at_centroid every perturbation (and the
  // nominal part) has C at its centroid, so the nominal plan must use the centroid too.
  v1::JobSpec base;
  v1::Part* part = base.mutable_part();
  for (auto [x, y] : {std::pair{0.0, 0.0}, {60.0, 0.0}, {60.0, 30.0}, {0.0, 30.0}}) {
    v1::Point2* p = part->add_vertices();
    p->set_x(x);
    p->set_y(y);
  }
  part->mutable_center_of_mass()->set_x(50);
  part->mutable_center_of_mass()->set_y(5);
  part->mutable_tolerance()->set_vertex_sigma(0.5);
  part->mutable_tolerance()->set_com_at_centroid(true);
  base.set_perturbations(100);
  LocalJobRunner runner(2);
  Result<CompareOutput> out = RunCompare(base, runner);
  ASSERT_TRUE(out.ok()) << out.status().message();

  v1::JobSpec nominal = base;  // built by hand: zero tolerance, C at the centroid
  nominal.mutable_part()->mutable_tolerance()->Clear();
  nominal.mutable_part()->mutable_tolerance()->set_preset(v1::Tolerance::PRESET_NONE);
  nominal.mutable_part()->mutable_tolerance()->set_com_at_centroid(true);
  nominal.set_perturbations(3);
  Result<v1::PlanResult> plan = PlanJobLocally(nominal, 2);
  ASSERT_TRUE(plan.ok());
  std::vector<std::uint32_t> tied;
  for (const v1::CandidateResult& c : plan->candidates()) {
    if (c.q() == plan->q_star()) tied.push_back(c.pose().index());
  }
  ASSERT_EQ(static_cast<std::size_t>(out->result.tied_indices_size()), tied.size());
  for (std::size_t i = 0; i < tied.size(); ++i) {
    EXPECT_EQ(out->result.tied_indices(static_cast<int>(i)), tied[i]);
  }
}

TEST(Compare, MedianMeanAndRobustShareFollowTheTiedGrasps) {
  const v1::JobSpec base = ExampleJob("z_bracket", 300);
  LocalJobRunner runner(2);
  Result<CompareOutput> out = RunCompare(base, runner);
  ASSERT_TRUE(out.ok()) << out.status().message();
  const v1::CompareResult& r = out->result;
  ASSERT_GE(r.tied_grasps_size(), 3);
  std::vector<double> q;
  int at_least_best = 0;
  for (const v1::CompareGrasp& g : r.tied_grasps()) {
    q.push_back(g.q());
    at_least_best += g.q() >= r.robust_best().q() ? 1 : 0;
  }
  std::sort(q.begin(), q.end());
  const std::size_t n = q.size();
  const double median = n % 2 ? q[n / 2] : (q[n / 2 - 1] + q[n / 2]) / 2;
  double mean = 0;
  for (double x : q) mean += x / static_cast<double>(n);
  EXPECT_DOUBLE_EQ(r.tied_median_q(), median);
  EXPECT_NEAR(r.tied_mean_q(), mean, 1e-12);
  EXPECT_DOUBLE_EQ(r.tied_robust_best_fraction(), static_cast<double>(at_least_best) / static_cast<double>(n));
  EXPECT_DOUBLE_EQ(r.drop_median(), 1 - median / r.robust_best().q());
}

}  // namespace
}  // namespace tolgrasp::analysis
