// The bound study on real parts, run in-process: the bound brackets the threshold on both
// sides (checked by independent plans), it scales exactly with the part, agrees under rigid
// motion within its statistical spread, and the tolerance groups are what the paper says.
#include "analysis/bound.h"

#include <gtest/gtest.h>

#include "analysis/tolerance_groups.h"
#include "tests/analysis/study_test_util.h"

namespace tolgrasp::analysis {
namespace {

using testing::ExampleJob;
using testing::Transformed;

// Q of `grasp` with `group` at `sigma`, by a plan of its own.
double QAt(const v1::JobSpec& base_spec, std::uint32_t grasp, ToleranceGroup group, double sigma) {
  Result<ResolvedJob> base = ResolveJob(base_spec);
  EXPECT_TRUE(base.ok()) << base.status().message();
  const Grasp& g = base->model.candidates[grasp];
  const v1::JobSpec job = SingleGraspJob(
      *base, ToProto(g, 0), GroupTolerance(*base, group, static_cast<std::size_t>(g.edge), sigma));
  Result<v1::PlanResult> plan = PlanJobLocally(job, 2);
  EXPECT_TRUE(plan.ok()) << plan.status().message();
  return plan->candidates(0).q();
}

const v1::GroupBound& Group(const v1::BoundResult& r, const std::string& name) {
  for (const v1::GroupBound& g : r.groups()) {
    if (g.group() == name) return g;
  }
  ADD_FAILURE() << "no group " << name;
  return r.groups(0);
}

BoundOptions Fast(double quality) {
  BoundOptions o;
  o.quality_threshold = quality;
  o.replan = false;
  return o;
}

TEST(Bound, BracketsTheThresholdOnBothSidesCheckedByIndependentPlans) {
  for (const char* part : {"rectangle", "l_bracket"}) {
    SCOPED_TRACE(part);
    const v1::JobSpec base = ExampleJob(part);
    LocalJobRunner runner(2);
    Result<v1::BoundResult> r = RunBound(base, Fast(0.8), runner);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ASSERT_EQ(r->groups_size(), 4);
    int bounded = 0;
    for (const v1::GroupBound& g : r->groups()) {
      SCOPED_TRACE(g.group());
      const ToleranceGroup group = *ParseToleranceGroup(g.group());
      ASSERT_TRUE(g.attainable());
      EXPECT_GE(g.q_at_bound(), 0.8);
      EXPECT_EQ(QAt(base, r->grasp(), group, g.max_sigma()), g.q_at_bound());
      if (!g.reached()) continue;
      ++bounded;
      EXPECT_LT(QAt(base, r->grasp(), group, 1.25 * g.max_sigma()), 0.8);
      EXPECT_LT(g.q_above_bound(), 0.8);
      EXPECT_GT(g.sigma_above(), g.max_sigma());
      EXPECT_LE(g.sigma_above() - g.max_sigma(), 0.01 * g.sigma_above() * (1 + 1e-12));
      EXPECT_LE(g.q_at_bound_lower(), g.q_at_bound());
      EXPECT_GE(g.q_at_bound_upper(), g.q_at_bound());
    }
    EXPECT_GE(bounded, 3);
    // Each curve holds the searched points and the grid k * top / 8, k = 0..8, with top twice
    // the bound or the cap.
    for (const v1::BoundCurve& c : r->curve()) {
      SCOPED_TRACE(c.group());
      for (int i = 1; i < c.points_size(); ++i) {
        EXPECT_LT(c.points(i - 1).sigma(), c.points(i).sigma());
      }
      const v1::GroupBound& g = Group(*r, c.group());
      if (!g.reached()) continue;
      const double top = std::min(2 * g.max_sigma(), r->sigma_cap());  // never above the cap
      for (int k = 0; k <= 8; ++k) {
        const double sigma = top * k / 8;
        bool found = false;
        for (const v1::BoundPoint& p : c.points()) found = found || p.sigma() == sigma;
        EXPECT_TRUE(found) << "grid point " << k << " sigma " << sigma;
      }
    }
  }
}

TEST(Bound, GivenGraspAndBestAgreeAndTheGroupsAreTheEdgeEnds) {
  const v1::JobSpec base = ExampleJob("l_bracket");
  LocalJobRunner runner(2);
  BoundOptions o = Fast(0.7);
  o.groups = {ToleranceGroup::kNearEdge};
  Result<v1::BoundResult> best = RunBound(base, o, runner);
  ASSERT_TRUE(best.ok()) << best.status().message();
  EXPECT_TRUE(best->best());
  o.grasp = best->grasp();
  Result<v1::BoundResult> given = RunBound(base, o, runner);
  ASSERT_TRUE(given.ok()) << given.status().message();
  EXPECT_FALSE(given->best());
  EXPECT_EQ(given->groups(0).max_sigma(), best->groups(0).max_sigma());

  Result<ResolvedJob> resolved = ResolveJob(base);
  const std::size_t n = resolved->model.part.outline.size();
  const std::size_t edge = static_cast<std::size_t>(resolved->model.candidates[best->grasp()].edge);
  ASSERT_EQ(best->groups(0).vertices_size(), 2);
  EXPECT_EQ(best->groups(0).vertices(0), std::min(edge, (edge + 1) % n));
  EXPECT_EQ(best->groups(0).vertices(1), std::max(edge, (edge + 1) % n));
  EXPECT_EQ(GroupVertices(ToleranceGroup::kOther, n, edge).size(), n - 2);
  EXPECT_EQ(GroupVertices(ToleranceGroup::kAll, n, edge).size(), n);
}

TEST(Bound, ExplicitToleranceResolvesToThePartsOwnModelBitForBit) {
  for (const char* part : {"gusseted_bracket", "rectangle"}) {
    SCOPED_TRACE(part);
    v1::JobSpec job = ExampleJob(part, 200);
    Result<ResolvedJob> resolved = ResolveJob(job);
    ASSERT_TRUE(resolved.ok());
    v1::JobSpec explicit_job = resolved->spec;
    *explicit_job.mutable_part()->mutable_tolerance() = ExplicitTolerance(*resolved);
    Result<v1::PlanResult> a = PlanJobLocally(job, 2);
    Result<v1::PlanResult> b = PlanJobLocally(explicit_job, 2);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->candidates_size(), b->candidates_size());
    for (int i = 0; i < a->candidates_size(); ++i) {
      EXPECT_EQ(a->candidates(i).successes(), b->candidates(i).successes()) << i;
    }
  }
  // The paper's preset, written out, too.
  v1::JobSpec preset = ExampleJob("rectangle", 200);
  preset.mutable_part()->clear_tolerance();
  Result<ResolvedJob> resolved = ResolveJob(preset);
  ASSERT_TRUE(resolved.ok());
  const v1::Tolerance t = ExplicitTolerance(*resolved);
  v1::JobSpec again = resolved->spec;
  *again.mutable_part()->mutable_tolerance() = t;
  Result<ResolvedJob> back = ResolveJob(again);
  ASSERT_TRUE(back.ok()) << back.status().message();
  for (std::size_t i = 0; i < resolved->model.tolerance.vertex_covariance.size(); ++i) {
    EXPECT_EQ(back->model.tolerance.vertex_covariance[i], resolved->model.tolerance.vertex_covariance[i]);
  }
  EXPECT_EQ(back->model.tolerance.com_covariance, resolved->model.tolerance.com_covariance);
}

TEST(Bound, ScalesLinearlyWithAUniformScalingOfThePart) {
  const v1::JobSpec base = ExampleJob("l_bracket", 300);
  LocalJobRunner runner(2);
  Result<v1::BoundResult> a = RunBound(base, Fast(0.8), runner);
  Result<v1::BoundResult> b = RunBound(Transformed(base, 0, 2.0, 0, 0), Fast(0.8), runner);
  Result<v1::BoundResult> c = RunBound(Transformed(base, 0, 0.25, 0, 0), Fast(0.8), runner);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(b->grasp(), a->grasp());
  EXPECT_EQ(c->grasp(), a->grasp());
  for (int i = 0; i < a->groups_size(); ++i) {
    SCOPED_TRACE(a->groups(i).group());
    // Powers of two are exact: the search visits exactly scaled sigmas, and the perturbations
    // at them are exactly scaled parts, so every Q is the same.
    EXPECT_EQ(b->groups(i).max_sigma(), 2.0 * a->groups(i).max_sigma());
    EXPECT_EQ(c->groups(i).max_sigma(), 0.25 * a->groups(i).max_sigma());
    EXPECT_EQ(b->groups(i).q_at_bound(), a->groups(i).q_at_bound());
  }
}

TEST(Bound, AgreesUnderRigidMotionWithinItsStatisticalSpread) {
  // A rigid motion changes which draw lands where (the noise is not rotated with the part),
  // so the two frames agree in distribution, not draw by draw: at every sigma both visit, the
  // two Q differ by at most 4 standard errors of a difference of binomials, and the bound
  // found in the moved frame, evaluated back in the original one, has Q within 4 standard
  // errors of the threshold. (The bound itself can move by 15% where Q(sigma) is flat.)
  constexpr std::uint32_t kN = 1500;
  const v1::JobSpec base = ExampleJob("rectangle", kN);
  LocalJobRunner runner(2);
  BoundOptions o = Fast(0.8);
  o.groups = {ToleranceGroup::kNearEdge, ToleranceGroup::kOther, ToleranceGroup::kAll};
  Result<v1::BoundResult> a = RunBound(base, o, runner);
  ASSERT_TRUE(a.ok());
  o.grasp = a->grasp();  // the same pose: candidates are generated in the same order
  for (const v1::JobSpec& moved : {Transformed(base, 1, 1.0, 100, -50),
                                   Transformed(base, 2, 1.0, -7, 3), Transformed(base, 0, 1.0, 1000, 0)}) {
    Result<v1::BoundResult> b = RunBound(moved, o, runner);
    ASSERT_TRUE(b.ok());
    for (int i = 0; i < a->groups_size(); ++i) {
      SCOPED_TRACE(a->groups(i).group());
      ASSERT_EQ(b->groups(i).group(), a->groups(i).group());
      int common = 0;
      for (const v1::BoundPoint& p : a->curve(i).points()) {
        for (const v1::BoundPoint& q : b->curve(i).points()) {
          if (p.sigma() != q.sigma()) continue;
          ++common;
          const double se = std::sqrt((p.q() * (1 - p.q()) + q.q() * (1 - q.q())) / kN);
          EXPECT_NEAR(p.q(), q.q(), 4 * se + 1.0 / kN) << "sigma " << p.sigma();
        }
      }
      EXPECT_GE(common, 3);
      const ToleranceGroup group = *ParseToleranceGroup(a->groups(i).group());
      const double se = std::sqrt(2 * 0.8 * 0.2 / kN);
      EXPECT_NEAR(QAt(base, a->grasp(), group, b->groups(i).max_sigma()), 0.8, 4 * se);
    }
  }
}

TEST(Bound, BadOptionsNameTheField) {
  const v1::JobSpec base = ExampleJob("rectangle", 50);
  LocalJobRunner runner(1);
  BoundOptions o = Fast(0.0);
  Result<v1::BoundResult> r = RunBound(base, o, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("quality"), std::string::npos) << r.status().message();
  o = Fast(0.8);
  o.grasp = 100000;
  r = RunBound(base, o, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("grasp"), std::string::npos);
  EXPECT_NE(r.status().message().find("100000"), std::string::npos);
  o = Fast(0.8);
  o.groups = {ToleranceGroup::kCom, ToleranceGroup::kCom};
  r = RunBound(base, o, runner);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("groups"), std::string::npos);
}

TEST(Bound, ComGroupIsNotApplicableWhenTheCentreOfMassIsTheCentroid) {
  v1::JobSpec base = ExampleJob("rectangle", 100);
  base.mutable_part()->mutable_tolerance()->clear_com_sigma();
  base.mutable_part()->mutable_tolerance()->set_com_at_centroid(true);
  LocalJobRunner runner(2);
  BoundOptions o = Fast(0.8);
  o.groups = {ToleranceGroup::kCom};
  Result<v1::BoundResult> r = RunBound(base, o, runner);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_NE(r->groups(0).note().find("not applicable"), std::string::npos);
}

TEST(Bound, ReplannedQStarBoundIsAtLeastTheGraspsOwn) {
  // Q* at any sigma is the maximum over grasps including this one, so with common random
  // numbers the re-planned curve lies on or above the grasp's `all` curve point by point.
  const v1::JobSpec base = ExampleJob("rectangle", 300);
  LocalJobRunner runner(2);
  BoundOptions o;
  o.quality_threshold = 0.8;
  o.groups = {ToleranceGroup::kAll};
  Result<v1::BoundResult> r = RunBound(base, o, runner);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const v1::GroupBound& all = r->groups(0);
  ASSERT_TRUE(all.has_replanned_max_sigma());
  ASSERT_EQ(r->curve_size(), 2);
  for (const v1::BoundPoint& p : r->curve(0).points()) {
    for (const v1::BoundPoint& q : r->curve(1).points()) {
      if (p.sigma() == q.sigma()) {
        EXPECT_GE(q.q(), p.q()) << p.sigma();
      }
    }
  }
}

}  // namespace
}  // namespace tolgrasp::analysis

namespace tolgrasp::analysis {
namespace {

TEST(Bound, GroupsNamePartFileVerticesOfAClockwisePartWithAMergedVertex) {
  // File order is clockwise with a collinear vertex 4 at (30, 0) on the bottom edge: the
  // outline is re-ordered and vertex 4 merged away. The top edge runs between file vertices 1
  // (0, 30) and 2 (60, 30); the bottom edge between 3 (60, 0) and 0 (0, 0).
  v1::JobSpec base;
  v1::Part* part = base.mutable_part();
  for (auto [x, y] : {std::pair{0.0, 0.0}, {0.0, 30.0}, {60.0, 30.0}, {60.0, 0.0}, {30.0, 0.0}}) {
    v1::Point2* p = part->add_vertices();
    p->set_x(x);
    p->set_y(y);
  }
  part->mutable_tolerance()->set_vertex_sigma(0.5);
  part->mutable_tolerance()->set_com_sigma(0.5);
  base.set_perturbations(50);
  Result<ResolvedJob> resolved = ResolveJob(base);
  ASSERT_TRUE(resolved.ok()) << resolved.status().message();
  LocalJobRunner runner(2);
  int checked = 0;
  for (std::uint32_t i = 0; i < resolved->model.candidates.size(); ++i) {
    const double y = resolved->model.candidates[i].p_P.y();
    if (y != 30.0 && y != 0.0) continue;
    BoundOptions o = Fast(0.5);
    o.grasp = i;
    o.groups = {ToleranceGroup::kNearEdge, ToleranceGroup::kOther};
    Result<v1::BoundResult> r = RunBound(base, o, runner);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const std::vector<std::uint32_t> near = {r->groups(0).vertices().begin(), r->groups(0).vertices().end()};
    const std::vector<std::uint32_t> other = {r->groups(1).vertices().begin(), r->groups(1).vertices().end()};
    if (y == 30.0) {
      EXPECT_EQ(near, (std::vector<std::uint32_t>{1, 2}));
      EXPECT_EQ(other, (std::vector<std::uint32_t>{0, 3}));
    } else {
      EXPECT_EQ(near, (std::vector<std::uint32_t>{0, 3}));
      EXPECT_EQ(other, (std::vector<std::uint32_t>{1, 2}));
    }
    if (++checked >= 4) break;
  }
  EXPECT_GE(checked, 2);
}

TEST(Bound, ExplicitToleranceKeepsCovariancesScaleAndTheCentroidRule) {
  v1::JobSpec job = ExampleJob("gusseted_bracket", 200);
  v1::Tolerance* t = job.mutable_part()->mutable_tolerance();
  t->clear_vertex_sigma();
  t->mutable_vertex_covariance()->set_xx(0.5);
  t->mutable_vertex_covariance()->set_xy(0.2);
  t->mutable_vertex_covariance()->set_yy(0.3);
  t->clear_com_sigma();
  t->set_com_at_centroid(true);
  t->set_scale(1.7);
  Result<ResolvedJob> resolved = ResolveJob(job);
  ASSERT_TRUE(resolved.ok()) << resolved.status().message();
  v1::JobSpec again = resolved->spec;
  *again.mutable_part()->mutable_tolerance() = ExplicitTolerance(*resolved);
  Result<ResolvedJob> back = ResolveJob(again);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_TRUE(back->model.tolerance.com_at_centroid);
  for (std::size_t i = 0; i < resolved->model.tolerance.vertex_covariance.size(); ++i) {
    EXPECT_EQ(back->model.tolerance.vertex_covariance[i], resolved->model.tolerance.vertex_covariance[i]) << i;
  }
  Result<v1::PlanResult> a = PlanJobLocally(job, 2);
  Result<v1::PlanResult> b = PlanJobLocally(again, 2);
  ASSERT_TRUE(a.ok() && b.ok());
  for (int i = 0; i < a->candidates_size(); ++i) {
    EXPECT_EQ(a->candidates(i).successes(), b->candidates(i).successes()) << i;
  }
}

TEST(Bound, NothingIsEvaluatedAboveTheCapAndABadCapNamesTheField) {
  const v1::JobSpec base = ExampleJob("rectangle", 200);
  LocalJobRunner runner(2);
  BoundOptions o = Fast(0.9);
  o.groups = {ToleranceGroup::kNearEdge};
  o.sigma_cap = 3.5;
  Result<v1::BoundResult> r = RunBound(base, o, runner);
  ASSERT_TRUE(r.ok()) << r.status().message();
  for (const v1::BoundPoint& p : r->curve(0).points()) EXPECT_LE(p.sigma(), 3.5);
  for (double bad : {1e200, 1e-300, -1.0}) {
    o.sigma_cap = bad;
    Result<v1::BoundResult> e = RunBound(base, o, runner);
    ASSERT_FALSE(e.ok());
    EXPECT_NE(e.status().message().find("sigma_cap"), std::string::npos) << e.status().message();
  }
}

TEST(Bound, ReplannedPointsOfAnAdaptiveBaseUseTheConfirmedCounts) {
  v1::JobSpec base = ExampleJob("l_bracket", 500);
  base.clear_perturbations();
  base.add_perturbations_per_round(20);
  base.add_perturbations_per_round(480);
  base.mutable_confirmation()->set_perturbations(300);
  LocalJobRunner runner(2);
  BoundOptions o;
  o.quality_threshold = 0.9;
  o.groups = {ToleranceGroup::kAll};
  Result<v1::BoundResult> r = RunBound(base, o, runner);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->curve_size(), 2);
  for (const v1::BoundPoint& p : r->curve(1).points()) {
    EXPECT_DOUBLE_EQ(p.q(), static_cast<double>(p.successes()) / static_cast<double>(p.trials()));
    EXPECT_EQ(p.trials(), 300u);  // the confirmation set, not the 500 of the selection
    EXPECT_LE(p.q_lower(), p.q());
    EXPECT_GE(p.q_upper(), p.q());
  }
}

}  // namespace
}  // namespace tolgrasp::analysis
