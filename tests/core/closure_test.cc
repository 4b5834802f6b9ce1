// f_beta on hand-built parts, each outcome worked out on paper in the comment, and the
// interval set (fast path) against direct evaluation at many placements.
#include "core/closure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/closure_intervals.h"
#include "core/grasp_evaluator.h"

namespace tolgrasp {
namespace {

// Jaw 1 flush on edge `e` of v: o = v_e, u = unit(v_e+1 - v_e), contact section the edge.
AlignedJaw JawOnEdge(const std::vector<Vec2>& v, int e) {
  const std::size_t i = static_cast<std::size_t>(e);
  const Vec2 d = v[(i + 1) % v.size()] - v[i];
  AlignedJaw jaw;
  jaw.o_P = v[i];
  jaw.u_P = d.normalized();
  jaw.contact_lo = 0;
  jaw.contact_hi = d.norm();
  jaw.edge = e;
  return jaw;
}

ClosureOutcome At(const std::vector<Vec2>& v, const AlignedJaw& jaw, double t, double w,
                  double mu, MechanicsModel model = MechanicsModel::kDefault) {
  PerturbedPart part;
  part.v_P = v;
  return EvaluateClosureAt(part, jaw, t, Gripper{w, mu, model});
}

// Rectangle 4 x 2, jaw 1 on the bottom edge (s along x, h = y), w = 1, t = 1: band [1, 2].
// The highest points in the band are the top edge y = 2 (corners at s = 1 and s = 2 on edge 2,
// which is parallel to the jaws: flush). Its projection [1, 2] overlaps C(1) = [0,4]^[1,2]:
// friction closure, whatever mu (also mu = 0).
TEST(ClosureTest, RectangleFrictionClosure) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 2}, {0, 2}};
  const AlignedJaw jaw = JawOnEdge(v, 0);
  for (double mu : {0.0, 0.3, 0.7}) {
    const ClosureOutcome o = At(v, jaw, 1.0, 1.0, mu);
    EXPECT_EQ(o.mode, ClosureMode::kFriction) << "mu " << mu;
    EXPECT_EQ(o.contact.kind, JawTwoContactKind::kFlushEdge);
    EXPECT_EQ(o.contact.feature, 2);
    EXPECT_DOUBLE_EQ(o.contact.h, 2.0);
  }
  // Rotating the whole problem changes nothing (the rectangle's top stays flush within
  // kFlushSlope despite rounding).
  const double a = 0.7;
  const Mat2 r = (Mat2() << std::cos(a), -std::sin(a), std::sin(a), std::cos(a)).finished();
  std::vector<Vec2> rotated;
  for (const Vec2& p : v) rotated.push_back(r * p + Vec2(3, -1));
  const ClosureOutcome o = At(rotated, JawOnEdge(rotated, 0), 1.0, 1.0, 0.0);
  EXPECT_EQ(o.mode, ClosureMode::kFriction);
  // Placements with no jaw-1 support inside the band: t < 0 - w or t > 4.
  EXPECT_EQ(At(v, jaw, -1.5, 1.0, 0.5).failure, ClosureFailure::kNoJawOneSupport);
  EXPECT_EQ(At(v, jaw, 4.5, 1.0, 0.5).failure, ClosureFailure::kNoJawOneSupport);
}

// Trapezoid (0,0) (4,0) (4,3) (0,1); jaw 1 on the bottom (section [0, 4]), w = 1, t = 1.
// The top edge 2 runs from (4,3) down to (0,1): slope 0.5, its normal is atan(0.5) = 26.6 deg
// off the squeeze direction. Highest point of band [1, 2]: jaw 2's right corner at s = 2,
// h = 2, on edge 2.
//  - mu = 0.6 (cone 31 deg): inside the cone, corner foot s = 2 in [0, 4]: friction closure.
//  - mu = 0.3 (cone 16.7 deg): too steep. The corner slides downhill (toward smaller s) to
//    edge 2's lower end v3 = (0, 1), reached at t' = 0 - w = -1. On the way (t in (-1, 1]) the
//    right corner on edge 2 stays the highest point of the band (v3 and v0 are lower). At
//    t' = -1 the band is [-1, 0]: v3 is the highest point, strictly convex (cross of
//    (-4,-2), (0,-1) = 4 > 0) and its foot s = 0 lies in C(-1) = [0, 0]: slip closure,
//    ending in convex-vertex closure.
TEST(ClosureTest, SteepFarEdgeFrictionOrSlip) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 3}, {0, 1}};
  const AlignedJaw jaw = JawOnEdge(v, 0);
  const ClosureOutcome friction = At(v, jaw, 1.0, 1.0, 0.6);
  EXPECT_EQ(friction.mode, ClosureMode::kFriction);
  EXPECT_EQ(friction.contact.kind, JawTwoContactKind::kCornerOnEdge);
  EXPECT_EQ(friction.contact.feature, 2);
  EXPECT_EQ(friction.contact.band_end, +1);
  EXPECT_DOUBLE_EQ(friction.contact.s, 2.0);
  EXPECT_DOUBLE_EQ(friction.contact.h, 2.0);

  // Edge 2 makes alpha = atan(0.5) = 26.57 deg with the jaws: the paper's translation slides
  // into slip closure; the default model credits no slip closure (rule 2b): slip_tips.
  const ClosureOutcome slip = At(v, jaw, 1.0, 1.0, 0.3, MechanicsModel::kPaper);
  EXPECT_EQ(slip.mode, ClosureMode::kSlip);
  EXPECT_DOUBLE_EQ(slip.slip_end_t, -1.0);
  EXPECT_EQ(slip.slip_end_mode, ClosureMode::kConvexVertex);
  EXPECT_EQ(slip.slip_end_contact.kind, JawTwoContactKind::kVertex);
  EXPECT_EQ(slip.slip_end_contact.feature, 3);
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.3).failure, ClosureFailure::kSlipTips);
  // mu = 0: the paper's translation still slides into convex-vertex closure (no friction
  // used); the default model fails it.
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.0, MechanicsModel::kPaper).mode, ClosureMode::kSlip);
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.0).failure, ClosureFailure::kSlipTips);
}

// Rule 2b (default model only): no slip closure. While jaw 2's corner slides, its force is on
// its cone's edge, tilted alpha - atan(mu) from the squeeze towards the band's outside: on the
// trapezoid above (right corner at (2, 2) on edge 2, alpha = 26.57 deg) with mu = 0.25 the tilt
// is 26.57 - 14.04 = 12.53 deg and the force line meets jaw 1's line at s = 2 + 2 tan(12.53
// deg) = 2.44, outside the band [1, 2]: no translation equilibrium, the part tips. The previous
// limit alpha <= 2 atan(mu) (28.07 deg here) credited this slide; the MuJoCo sweep found slides
// within that limit not held. Every steep corner fails in the default (here mu = 0, 0.2, 0.25
// and 0.45, all below the edge's slope 0.5), where the paper slides into closure; at mu = 0.5
// the edge is exactly on the cone: friction closure in the paper, steep by the 5% friction
// margin in the default. And the review's case, mu = 0.15 on a 20.2 degree edge: (0,0) (4,0)
// (4, 1 + 4 tan 20.2deg) (0,1).
TEST(ClosureTest, DefaultModelCreditsNoSlipClosure) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 3}, {0, 1}};
  const AlignedJaw jaw = JawOnEdge(v, 0);
  for (const double mu : {0.0, 0.2, 0.25, 0.45}) {
    const ClosureOutcome tips = At(v, jaw, 1.0, 1.0, mu);
    EXPECT_EQ(tips.mode, ClosureMode::kNone) << mu;
    EXPECT_EQ(tips.failure, ClosureFailure::kSlipTips) << mu;
    EXPECT_EQ(tips.contact.kind, JawTwoContactKind::kCornerOnEdge);
    EXPECT_EQ(tips.contact.feature, 2);
    EXPECT_EQ(At(v, jaw, 1.0, 1.0, mu, MechanicsModel::kPaper).mode, ClosureMode::kSlip) << mu;
  }
  // At the cone (|dh| = mu |ds|, slope 0.5) the paper closes by friction; the default needs
  // the 5% friction margin (slope <= 0.95 mu): steep, slip_tips (FrictionMarginOfTheDefault).
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.5).failure, ClosureFailure::kSlipTips);
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.5, MechanicsModel::kPaper).mode, ClosureMode::kFriction);
  const double rise = 4 * std::tan(20.2 * std::numbers::pi / 180);
  const std::vector<Vec2> review = {{0, 0}, {4, 0}, {4, 1 + rise}, {0, 1}};
  EXPECT_EQ(At(review, JawOnEdge(review, 0), 1.0, 1.0, 0.15).failure, ClosureFailure::kSlipTips);
  EXPECT_EQ(At(review, JawOnEdge(review, 0), 1.0, 1.0, 0.15, MechanicsModel::kPaper).mode,
            ClosureMode::kSlip);
  // The fast path agrees: no placement of the slide closes in the default model.
  for (const double mu : {0.2, 0.25}) {
    ClosureGeometry geometry;
    geometry.Reset(v, jaw, Gripper{1.0, mu});
    ClosureIntervals intervals;
    intervals.Prepare(geometry);
    EXPECT_FALSE(intervals.Contains(1.0, 1.0));
    geometry.Reset(v, jaw, Gripper{1.0, mu, MechanicsModel::kPaper});
    intervals.Prepare(geometry);
    EXPECT_TRUE(intervals.Contains(1.0, 1.0));
  }
}

// Friction margin (default model, kFrictionMargin = 0.05): rule 1 needs |dh| <= 0.95 mu |ds|.
// The trapezoid's edge 2 has slope 0.5 (26.57 deg). mu = 0.52: 0.95 x 0.52 = 0.494 < 0.5, so
// the default calls the corner steep (slip_tips) while the paper closes by friction (0.5 <=
// 0.52); mu = 0.53: 0.5035 >= 0.5, friction closure in both. Flush contacts need no friction
// and are unaffected: the rectangle's top at mu = 0 still closes.
TEST(ClosureTest, FrictionMarginOfTheDefault) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 3}, {0, 1}};
  const AlignedJaw jaw = JawOnEdge(v, 0);
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.52).failure, ClosureFailure::kSlipTips);
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.52, MechanicsModel::kPaper).mode, ClosureMode::kFriction);
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.53).mode, ClosureMode::kFriction);
  EXPECT_EQ(At(v, jaw, 1.0, 1.0, 0.53, MechanicsModel::kPaper).mode, ClosureMode::kFriction);
  const std::vector<Vec2> rect = {{0, 0}, {4, 0}, {4, 2}, {0, 2}};
  EXPECT_EQ(At(rect, JawOnEdge(rect, 0), 1.0, 1.0, 0.0).mode, ClosureMode::kFriction);
  // The fast path agrees at both.
  for (const double mu : {0.52, 0.53}) {
    ClosureGeometry geometry;
    geometry.Reset(v, jaw, Gripper{1.0, mu});
    ClosureIntervals intervals;
    intervals.Prepare(geometry);
    EXPECT_EQ(intervals.Contains(1.0, 1.0), mu > 0.525) << mu;
  }
}

// Rule 3 end at a reflex vertex (the paper model; the default has no slip closure).
// (0,0) (6,0) (6,1) (1,2) (0,3), jaw 1 on the bottom (section [0, 6]), w = 2, mu = 0.5 (cone 26.57 deg). At t = 0.5
// (band [0.5, 2.5]) the highest point is the left corner on edge 3 ((1,2)->(0,3), slope 1, 45
// deg: steep, > 26.57 deg) at h = 2.5. It slides down to v3 = (1, 2), t' = 1. v3 is reflex
// (cross of (-5,1), (-1,1) = -4 < 0): the corner comes to rest against edge 2 ((6,1)->(1,2),
// slope 0.2 <= 0.5) at s = 1, inside [0, 6]: rule 1 on edge 2, slip closure ending in friction
// closure. Before the change: slip_end_fails (vertex_not_convex).
// mu = 0.15 in the paper model (the default tips: 45 > 17.06 deg): edge 2 (11.3 deg) is steep
// too, the slide would continue along it (no chains): slip_end_fails.
TEST(ClosureTest, SlipEndAtReflexVertexRestsOnAdjacentEdge) {
  const std::vector<Vec2> v = {{0, 0}, {6, 0}, {6, 1}, {1, 2}, {0, 3}};
  const AlignedJaw jaw = JawOnEdge(v, 0);
  for (const MechanicsModel model : {MechanicsModel::kPaper}) {
    const ClosureOutcome o = At(v, jaw, 0.5, 2.0, 0.5, model);
    EXPECT_EQ(o.mode, ClosureMode::kSlip) << ToString(o.failure) << " / "
                                          << ToString(o.slip_end_failure);
    EXPECT_DOUBLE_EQ(o.slip_end_t, 1.0);
    EXPECT_EQ(o.slip_end_mode, ClosureMode::kFriction);
    EXPECT_EQ(o.slip_end_contact.kind, JawTwoContactKind::kCornerOnEdge);
    EXPECT_EQ(o.slip_end_contact.feature, 2);
    EXPECT_EQ(o.slip_end_contact.band_end, -1);
    // Static at t' itself: the same rule.
    EXPECT_EQ(At(v, jaw, 1.0, 2.0, 0.5, model).mode, ClosureMode::kFriction);
    ClosureGeometry geometry;
    geometry.Reset(v, jaw, Gripper{2.0, 0.5, model});
    ClosureIntervals intervals;
    intervals.Prepare(geometry);
    EXPECT_TRUE(intervals.Contains(0.5, 1.0));
  }
  const ClosureOutcome chain = At(v, jaw, 0.5, 2.0, 0.15, MechanicsModel::kPaper);
  EXPECT_EQ(chain.failure, ClosureFailure::kSlipEndFails);
  EXPECT_EQ(chain.slip_end_failure, ClosureFailure::kVertexNotConvex);
  EXPECT_EQ(At(v, jaw, 0.5, 2.0, 0.15).failure, ClosureFailure::kSlipTips);
  EXPECT_EQ(At(v, jaw, 0.5, 2.0, 0.5).failure, ClosureFailure::kSlipTips);
  // The end configuration itself is rule 1 on edge 2 in the default too (no slide involved).
  EXPECT_EQ(At(v, jaw, 1.0, 2.0, 0.5).mode, ClosureMode::kFriction);
}

// Ties at a section end (2e). Jaw 1's support ends at contact_hi = 21.0005 as geometry
// computes it (one ulp low, 21.000499999999995, as the review's far-end support on a tee), jaw
// 2's right corner at s = t + w = 21.0005 on a friction edge: the squeeze line passes through
// the section's closed end, which the model counts as closure. Part (0,0) (30,0) (30,6) (0,5):
// edge 2 slope 1/30, highest at the band's right end. Before the change:
// friction_line_misses_support.
TEST(ClosureTest, SectionEndTieCloses) {
  const std::vector<Vec2> v = {{0, 0}, {30, 0}, {30, 6}, {0, 5}};
  AlignedJaw jaw = JawOnEdge(v, 0);
  const double w = 7.0;
  jaw.contact_hi = std::nextafter(21.0005, 0.0);
  const double t = 21.0005 - w;
  ASSERT_GT(t + w, jaw.contact_hi);  // the tie as rounding left it
  const ClosureOutcome o = At(v, jaw, t, w, 0.5);
  EXPECT_EQ(o.mode, ClosureMode::kFriction) << ToString(o.failure);
  EXPECT_EQ(o.contact.band_end, +1);
  // A corner clearly past the end (by 1e-6 w) still fails.
  EXPECT_EQ(At(v, jaw, t + 1e-6 * w, w, 0.5).failure, ClosureFailure::kFrictionLineMissesSupport);
}

// Ties at a band end (2e): a slide of the RIGHT corner ends at t' = s(v_end) - w, and t' + w
// need not round back to s(v_end). (0,0) (4,0) (4,3) (0.1,1) (0,0.5), jaw 1 on the bottom,
// w = 0.7, mu = 0.3, the paper model (the default credits no slip closure, rule 2b): at t = 1
// the right corner on edge 2 ((4,3)->(0.1,1), 27.15 deg, steep: > atan(0.3) = 16.70 deg)
// slides to v3 = (0.1, 1), t' = 0.1 - 0.7 = -0.6, where
// (0.1 - 0.7) + 0.7 = 0.09999999999999998 < 0.1. v3 (convex, cross 1.75) must be in the band
// [t', t' + w] at its right end: convex-vertex closure. Before the change v3 fell out of the
// band by one ulp, jaw 2 met edge 3 (slope 5, steep): slip_end_fails.
TEST(ClosureTest, SlideTargetAtRightBandEndKeepsItsVertex) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 3}, {0.1, 1}, {0, 0.5}};
  ASSERT_LT((0.1 - 0.7) + 0.7, 0.1);
  const AlignedJaw jaw = JawOnEdge(v, 0);
  const ClosureOutcome o = At(v, jaw, 1.0, 0.7, 0.3, MechanicsModel::kPaper);
  EXPECT_EQ(o.mode, ClosureMode::kSlip) << ToString(o.failure) << " / "
                                        << ToString(o.slip_end_failure);
  EXPECT_EQ(o.slip_end_mode, ClosureMode::kConvexVertex);
  EXPECT_EQ(o.slip_end_contact.feature, 3);
  ClosureGeometry geometry;
  geometry.Reset(v, jaw, Gripper{0.7, 0.3, MechanicsModel::kPaper});
  ClosureIntervals intervals;
  intervals.Prepare(geometry);
  EXPECT_TRUE(intervals.Contains(1.0, 1.0));
}

// The same tilted far edge but extended beyond jaw 1's section: (0,0) (4,0) (4,3) (-1,0.5).
// Edge 2 from (4,3) to (-1,0.5), slope 0.5 > mu = 0.3. At t = 1 the right corner (s = 2, h = 2)
// is highest; it slides down to v3 = (-1, 0.5), reached at t' = -1 - 1 = -2. C(-2) =
// [0,4]^[-2,-1] is empty (the domain is [-1, 4]): jaw 1 would lose the part, so no closure.
TEST(ClosureTest, SteepFarEdgeSlidingOffTheSectionFails) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 3}, {-1, 0.5}};
  const ClosureOutcome o = At(v, JawOnEdge(v, 0), 1.0, 1.0, 0.3, MechanicsModel::kPaper);
  EXPECT_EQ(o.mode, ClosureMode::kNone);
  EXPECT_EQ(o.failure, ClosureFailure::kSlipEndFails);
  EXPECT_EQ(o.slip_end_failure, ClosureFailure::kNoJawOneSupport);
  EXPECT_DOUBLE_EQ(o.slip_end_t, -2.0);
}

// Slide blocked: (0,0) (4,0) (4,3) (1,1.5) (0,2.5), jaw 1 on the bottom, w = 1, mu = 0.3.
// At t = 2 (band [2, 3]) the highest point is the right corner on edge 2 ((4,3)->(1,1.5),
// slope 0.5, steep) at s = 3, h = 2.5. Its slide runs to v3 = (1, 1.5), t' = 0. On the way, at
// t = 0.5 (band [0.5, 1.5]) the right corner is at h = 1.75 while edge 3 ((1,1.5)->(0,2.5))
// at the left end s = 0.5 has h = 2.0: another feature is reached first -> slip blocked.
TEST(ClosureTest, SlipBlockedByAnotherFeature) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 3}, {1, 1.5}, {0, 2.5}};
  const ClosureOutcome o = At(v, JawOnEdge(v, 0), 2.0, 1.0, 0.3, MechanicsModel::kPaper);
  EXPECT_EQ(o.failure, ClosureFailure::kSlipBlocked);
  EXPECT_EQ(o.contact.kind, JawTwoContactKind::kCornerOnEdge);
  EXPECT_EQ(o.contact.feature, 2);
}

// Pentagon (0,0) (4,0) (4,1) (2,3) (0,1), jaw 1 on the bottom (section [0, 4]), w = 3,
// t = 0.5: band [0.5, 3.5]. Highest point: v3 = (2, 3) (the corners at s = 0.5 and 3.5 are at
// h = 1.5). v3 is convex, its foot s = 2 lies in C = [0.5, 3.5]: convex-vertex closure, also
// with mu = 0 and although both its edges (slope 1) are outside a mu = 0.1 cone.
TEST(ClosureTest, ConvexVertexOppositeSection) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 1}, {2, 3}, {0, 1}};
  for (double mu : {0.0, 0.1}) {
    const ClosureOutcome o = At(v, JawOnEdge(v, 0), 0.5, 3.0, mu);
    EXPECT_EQ(o.mode, ClosureMode::kConvexVertex);
    EXPECT_EQ(o.contact.kind, JawTwoContactKind::kVertex);
    EXPECT_EQ(o.contact.feature, 3);
    EXPECT_DOUBLE_EQ(o.contact.s, 2.0);
    EXPECT_DOUBLE_EQ(o.contact.h, 3.0);
    EXPECT_TRUE(o.contact.p_P.isApprox(Vec2(2, 3)));
  }
}

// The same apex but jaw 1 only touches s in [0, 1]: (0,0) (1,0) (4,0.5) (4,1) (2,3) (0,1),
// jaw 1 on edge 0 (section [0, 1]), w = 3, t = 0: band [0, 3], C(0) = [0, 1]. Highest point
// v4 = (2, 3) (the right corner on edge 3 at s = 3 has h = 2), convex, foot s = 2 outside
// [0, 1]: the squeeze would turn the part -> failure (vertex not opposite).
TEST(ClosureTest, ConvexVertexOutsideSectionFails) {
  const std::vector<Vec2> v = {{0, 0}, {1, 0}, {4, 0.5}, {4, 1}, {2, 3}, {0, 1}};
  const ClosureOutcome o = At(v, JawOnEdge(v, 0), 0.0, 3.0, 0.5);
  EXPECT_EQ(o.mode, ClosureMode::kNone);
  EXPECT_EQ(o.failure, ClosureFailure::kVertexNotOpposite);
  EXPECT_EQ(o.contact.feature, 4);
}

// Corner inside the friction cone but its squeeze line misses jaw 1's section:
// (0,0) (1,0) (4,0.5) (4,3) (0,2), jaw 1 on edge 0 (section [0, 1]), w = 1, mu = 0.5, t = 0.5:
// band [0.5, 1.5]. Edge 3 ((4,3)->(0,2), slope 0.25 < 0.5) is highest at the right corner
// s = 1.5, h = 2.375. Foot 1.5 is outside [0, 1]: failure. At t = 0 the corner is at s = 1,
// inside [0, 1]: friction closure (closed end of the interval).
TEST(ClosureTest, FrictionCornerMissingSectionFails) {
  const std::vector<Vec2> v = {{0, 0}, {1, 0}, {4, 0.5}, {4, 3}, {0, 2}};
  const AlignedJaw jaw = JawOnEdge(v, 0);
  EXPECT_EQ(At(v, jaw, 0.5, 1.0, 0.5).failure, ClosureFailure::kFrictionLineMissesSupport);
  EXPECT_EQ(At(v, jaw, 0.0, 1.0, 0.5).mode, ClosureMode::kFriction);
  // The fast path gives the same closed end: intervals = [-1, 0] up to the section's tie
  // margin kSectionTol * w = 1e-9 at its upper end.
  ClosureGeometry geometry;
  geometry.Reset(v, jaw, Gripper{1.0, 0.5});
  ClosureIntervals intervals;
  intervals.Prepare(geometry);
  ASSERT_EQ(intervals.intervals().size(), 1u) << intervals.intervals().size();
  EXPECT_DOUBLE_EQ(intervals.intervals()[0].lo, -1.0);  // no part in the band below -1
  EXPECT_NEAR(intervals.intervals()[0].hi, 1e-9, 1e-15);
  EXPECT_TRUE(intervals.intervals()[0].lo_closed);
  EXPECT_TRUE(intervals.intervals()[0].hi_closed);
  EXPECT_TRUE(intervals.Contains(-1.0, 0.0));
  EXPECT_TRUE(intervals.Contains(-1.0, std::nextafter(0.0, 1.0)));
  EXPECT_FALSE(intervals.Contains(-1.0, 2e-9));
}

// U-channel (0,0) (5,0) (5,3) (3.5,3) (3.5,1) (1.5,1) (1.5,3) (0,3), jaw 1 on the bottom
// (section [0, 5]). The part is a solid: jaw 2 meets the arm tops (h = 3), not the notch
// floor (h = 1).
//  - w = 3, t = 1: band [1, 4] straddles the notch [1.5, 3.5]; highest points h = 3 on both
//    arm tops (flush edges 6 and 2): their projections overlap C = [1, 4]: friction closure.
//  - w = 2, t = 2.5: band [2.5, 4.5] holds only the right arm top (edge 2, projection
//    [3.5, 4.5] overlaps C): friction closure on edge 2 at h = 3.
//  - w = 1, t = 2: band [2, 3] is inside the notch: jaw 2 reaches the floor (edge 4, h = 1).
TEST(ClosureTest, NonConvexNotch) {
  const std::vector<Vec2> v = {{0, 0}, {5, 0},   {5, 3}, {3.5, 3},
                               {3.5, 1}, {1.5, 1}, {1.5, 3}, {0, 3}};
  const AlignedJaw jaw = JawOnEdge(v, 0);
  const ClosureOutcome straddle = At(v, jaw, 1.0, 3.0, 0.5);
  EXPECT_EQ(straddle.mode, ClosureMode::kFriction);
  EXPECT_DOUBLE_EQ(straddle.contact.h, 3.0);
  EXPECT_GE(straddle.contact_count, 2);

  const ClosureOutcome one_arm = At(v, jaw, 2.5, 2.0, 0.5);
  EXPECT_EQ(one_arm.mode, ClosureMode::kFriction);
  EXPECT_EQ(one_arm.contact.kind, JawTwoContactKind::kFlushEdge);
  EXPECT_EQ(one_arm.contact.feature, 2);
  EXPECT_DOUBLE_EQ(one_arm.contact.h, 3.0);

  const ClosureOutcome floor = At(v, jaw, 2.0, 1.0, 0.5);
  EXPECT_EQ(floor.mode, ClosureMode::kFriction);
  EXPECT_EQ(floor.contact.feature, 4);
  EXPECT_DOUBLE_EQ(floor.contact.h, 1.0);
}

// mu = 0: friction closure needs a flush contact; a corner on any tilted edge is "steep".
// Tilted roof (0,0) (4,0) (4,2.2) (2,2.4) (0,2.2), jaw on the bottom, w = 1, t = 0.25:
// band [0.25, 1.25]; highest point the right corner on edge 3 ((2,2.4)->(0,2.2), slope 0.1).
//  - mu = 0.2: friction closure (foot 1.25 in [0, 4]).
//  - mu = 0: steep; in the paper model it slides down to v4 = (0, 2.2) at t' = -1; at t' the
//    band [-1, 0] holds v4 (convex, foot 0 in C(-1) = [0, 0]): slip closure. The default model
//    fails it: slip_tips (no slip closure, rule 2b).
//  - mu = 0, t = 1.5: band [1.5, 2.5] holds the apex v3 = (2, 2.4), convex, foot 2: convex-vertex.
TEST(ClosureTest, ZeroFrictionRules) {
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {4, 2.2}, {2, 2.4}, {0, 2.2}};
  const AlignedJaw jaw = JawOnEdge(v, 0);
  EXPECT_EQ(At(v, jaw, 0.25, 1.0, 0.2).mode, ClosureMode::kFriction);
  const ClosureOutcome slip = At(v, jaw, 0.25, 1.0, 0.0, MechanicsModel::kPaper);
  EXPECT_EQ(slip.mode, ClosureMode::kSlip);
  EXPECT_DOUBLE_EQ(slip.slip_end_t, -1.0);
  EXPECT_EQ(slip.slip_end_mode, ClosureMode::kConvexVertex);
  // The default model credits no slip closure (rule 2b): the steep corner fails, slip_tips.
  EXPECT_EQ(At(v, jaw, 0.25, 1.0, 0.0).failure, ClosureFailure::kSlipTips);
  EXPECT_EQ(At(v, jaw, 1.5, 1.0, 0.0).mode, ClosureMode::kConvexVertex);
}

// Laziness: a single-placement query evaluates only the pieces around it; listing the whole
// set evaluates every piece, and the answers do not change.
TEST(ClosureTest, IntervalsEvaluateLazily) {
  std::vector<Vec2> v = {{0, 0}, {100, 0}, {100, 40}};
  for (int i = 5; i >= 0; --i) {  // six rectangular teeth on top: 28 vertices
    const double x0 = i * 100.0 / 6;
    for (const Vec2& p : {Vec2(x0 + 12.5, 40), Vec2(x0 + 12.5, 25), Vec2(x0 + 4.2, 25),
                          Vec2(x0 + 4.2, 40)}) {
      v.push_back(p);
    }
  }
  v.push_back({0, 40});
  ClosureGeometry geometry;
  geometry.Reset(v, JawOnEdge(v, 0), Gripper{27, 0.7});
  ClosureIntervals intervals;
  intervals.Prepare(geometry);
  const bool at_50 = intervals.Contains(50.3, 50.3);
  EXPECT_EQ(at_50, geometry.ClosureAt(50.3).ok());
  const std::size_t lazy = intervals.pieces_evaluated();
  EXPECT_LE(lazy, 4u);
  EXPECT_FALSE(intervals.intervals().empty());
  EXPECT_GT(intervals.pieces_evaluated(), 20 * lazy);
  EXPECT_EQ(intervals.Contains(50.3, 50.3), at_50);
}

// ---- Fast path against direct evaluation -------------------------------------------------

// Random star-shaped polygon (simple, CCW, often non-convex), with occasional near-collinear
// vertices and exactly axis-parallel edges.
std::vector<Vec2> RandomPolygon(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> count(3, 14);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = count(rng);
  std::vector<double> angles;
  for (int i = 0; i < n; ++i) angles.push_back(unit(rng) * 2 * std::numbers::pi);
  std::sort(angles.begin(), angles.end());
  std::vector<Vec2> v;
  const bool convexish = unit(rng) < 0.3;
  for (int i = 0; i < n; ++i) {
    const double r = convexish ? 1.0 : 0.3 + 0.7 * unit(rng);
    v.emplace_back(r * std::cos(angles[static_cast<std::size_t>(i)]),
                   r * std::sin(angles[static_cast<std::size_t>(i)]));
  }
  if (unit(rng) < 0.2 && n >= 3) {
    // Near-collinear: insert a vertex just off the midpoint of edge 0.
    const Vec2 mid = 0.5 * (v[0] + v[1]);
    const Vec2 off = LeftPerp(v[1] - v[0]) * ((unit(rng) - 0.5) * 1e-7);
    v.insert(v.begin() + 1, mid + off);
  }
  return v;
}

bool Simple(const std::vector<Vec2>& v) { return IsSimplePolygon(v) && SignedArea(v) > 0; }

TEST(ClosureTest, IntervalsMatchDirectEvaluation) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0, closing = 0, failing = 0, slips = 0, ranges_closing = 0;
  ClosureGeometry geometry;
  ClosureIntervals intervals;
  std::vector<double> points, scratch;
  for (int trial = 0; trial < 400; ++trial) {
    const std::vector<Vec2> v = RandomPolygon(rng);
    if (!Simple(v)) continue;
    Gripper gripper{0.2 + 1.3 * unit(rng), unit(rng) < 0.15 ? 0.0 : 1.2 * unit(rng)};
    // Both models: the paper's has more slip closures, the default's more slip_tips.
    gripper.model = trial % 2 == 0 ? MechanicsModel::kDefault : MechanicsModel::kPaper;
    for (std::size_t e = 0; e < v.size(); ++e) {
      const AlignedJaw jaw = JawOnEdge(v, static_cast<int>(e));
      geometry.Reset(v, jaw, gripper);
      intervals.Prepare(geometry);
      const double lo = geometry.domain_lo() - 0.2, hi = geometry.domain_hi() + 0.2;
      // Uniform placements (independent of the breakpoints) and the breakpoints themselves.
      std::vector<double> ts;
      for (int k = 0; k < 60; ++k) ts.push_back(lo + (hi - lo) * unit(rng));
      points.clear();
      geometry.Breakpoints(lo, hi, &points, &scratch);
      ts.insert(ts.end(), points.begin(), points.end());
      // Half the lines are listed in full first, half are only queried lazily.
      const bool listed_first = (trial + static_cast<int>(e)) % 2 == 0;
      if (listed_first) intervals.intervals();
      std::vector<std::uint8_t> expected;
      for (double t : ts) {
        const ClosureOutcome direct = geometry.ClosureAt(t);
        expected.push_back(direct.ok() ? 1 : 0);
        ASSERT_EQ(intervals.Contains(t, t), direct.ok())
            << "trial " << trial << " edge " << e << " t " << t << " mode "
            << ToString(direct.mode) << " failure " << ToString(direct.failure);
        ++checked;
        (direct.ok() ? closing : failing)++;
        if (direct.mode == ClosureMode::kSlip) ++slips;
      }
      // The listed intervals agree with the queries (sorted, disjoint, maximal).
      const std::vector<ClosureInterval>& list = intervals.intervals();
      for (std::size_t k = 0; k < ts.size(); ++k) {
        bool in = false;
        for (const ClosureInterval& iv : list) {
          in = in || ((ts[k] > iv.lo || (iv.lo_closed && ts[k] == iv.lo)) &&
                      (ts[k] < iv.hi || (iv.hi_closed && ts[k] == iv.hi)));
        }
        ASSERT_EQ(in, expected[k] == 1) << "trial " << trial << " edge " << e << " t " << ts[k];
      }
      for (std::size_t k = 1; k < list.size(); ++k) {
        ASSERT_TRUE(list[k - 1].hi < list[k].lo ||
                    (list[k - 1].hi == list[k].lo && !list[k - 1].hi_closed && !list[k].lo_closed));
      }
      // Ranges: contained in one interval iff closure holds at every placement.
      for (int k = 0; k < 10; ++k) {
        double a = lo + (hi - lo) * unit(rng);
        double b = a + 0.3 * unit(rng) * unit(rng);
        const bool direct = ClosureHoldsOverRange(geometry, a, b, nullptr, &points, &scratch);
        ASSERT_EQ(intervals.Contains(a, b), direct) << "trial " << trial << " [" << a << ", "
                                                    << b << "]";
        ranges_closing += direct ? 1 : 0;
      }
    }
  }
  EXPECT_GT(checked, 50000);
  EXPECT_GT(closing, 1000);
  EXPECT_GT(failing, 1000);
  EXPECT_GT(slips, 100);
  EXPECT_GT(ranges_closing, 100);
}

}  // namespace
}  // namespace tolgrasp

namespace tolgrasp {
namespace {

// A wedge squeezed out of the jaws must never count as closure (found in review: it once did,
// through slip closure ending at the wedge's tip on jaw 1's own line, even with mu = 0).
// Triangle (0,0), (10,0), (10,10), C at its centroid (20/3, 10/3); jaw width 4. The grasp
// approaches the bottom edge from below at p = (5, 0), a = +y, side -1: the jaw extends along
// -LeftPerp(a) = +x, over x in [5, 9]. First contact is flush on edge 0 and C's foot x = 6.67
// lies inside [5, 9]: a zero-slip aligned push at t = 5. Jaw 2 closes from above over
// x in [5, 9]; the highest point of the band is the hypotenuse y = x at the band's right end
// (9, 9). The hypotenuse is 45 degrees from the jaws:
//   - mu = 0 or 0.5 (cone 0 or 26.6 degrees): too steep, jaw 2's corner slides down the
//     hypotenuse to its lower end, the tip (0, 0), which lies ON jaw 1's line: the wedge is
//     squeezed out from between the jaws. Expected: failure (squeezed_out).
//   - mu = 1.5 (cone 56.3 degrees): the corner sticks at (9, 9) and its squeeze line x = 9 meets
//     jaw 1's section [5, 9]: friction closure, success.
TEST(ClosureSqueezeTest, WedgeSqueezedOutOfTheJawsNeverCloses) {
  PerturbedPart wedge;
  wedge.v_P = {Vec2(0, 0), Vec2(10, 0), Vec2(10, 10)};
  wedge.p_PC = Vec2(20.0 / 3.0, 10.0 / 3.0);
  Grasp grasp;
  grasp.p_P = Vec2(5, 0);
  grasp.a_P = Vec2(0, 1);
  grasp.side = -1;
  for (double mu : {0.0, 0.5}) {
    const Gripper gripper{4.0, mu};
    const GraspTrace trace = ExplainGrasp(wedge, grasp, gripper);
    EXPECT_FALSE(trace.success) << "mu " << mu << ": " << trace.verdict;
    EXPECT_EQ(trace.stage, GraspTrace::Stage::kClosure) << trace.verdict;
    GraspEvaluator evaluator(gripper);
    evaluator.Reset(wedge);
    EXPECT_FALSE(evaluator.Succeeds(grasp)) << "mu " << mu;
  }
  const Gripper grippy{4.0, 1.5};
  const GraspTrace trace = ExplainGrasp(wedge, grasp, grippy);
  EXPECT_TRUE(trace.success) << trace.verdict;
  GraspEvaluator evaluator(grippy);
  evaluator.Reset(wedge);
  EXPECT_TRUE(evaluator.Succeeds(grasp));
}

}  // namespace
}  // namespace tolgrasp
