// f_alpha: every push rule of push.h (M1-M6) on hand-built cases whose outcome is worked out
// in the comment, plus an invariance property test (rotation, translation, uniform scaling).
//
// Most cases push the bottom edge of a part with a corner contact. Helper CornerGrasp(q, j)
// builds a grasp whose jaw corner (u = 0) arrives at q on the bottom edge with the jaw body
// along unit j, tilted below the edge, and approach a = the normal of j pointing up into the
// part; so the first contact is that corner on the bottom edge and the angle theta between
// jaw and edge is the tilt of j.
#include "core/push.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/first_contact.h"
#include "core/boundary_boxes.h"

namespace tolgrasp {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kTol = 1e-9;

Grasp CornerGrasp(Vec2 q, Vec2 j) {
  j.normalize();
  Grasp g;
  g.a_P = LeftPerp(j).y() > 0 ? LeftPerp(j) : Vec2(-LeftPerp(j));
  g.side = LeftPerp(g.a_P).dot(j) > 0 ? +1 : -1;  // jaw_dir_P() == j
  g.p_P = q - 3 * g.a_P;
  return g;
}

Vec2 Dir(double angle) { return {std::cos(angle), std::sin(angle)}; }

PerturbedPart MakePart(std::vector<Vec2> v, Vec2 c) {
  PerturbedPart p;
  p.v_P = std::move(v);
  p.p_PC = c;
  return p;
}

struct PushRun {
  FirstContact contact;
  PushOutcome push;
};

PushRun Evaluate(const PerturbedPart& part, const Grasp& g, double w, double mu) {
  PushRun r;
  r.contact = FindFirstContact(part.v_P, g, w);
  r.push = Push(part, g, r.contact, Gripper{w, mu});
  return r;
}

PushRun EvaluateModel(const PerturbedPart& part, const Grasp& g, double w, double mu,
                      MechanicsModel model);

// Rectangle (0,0) (10,0) (10,4) (0,4), C = (5,2): bottom edge e0 along +x, inward normal
// (0,1), r = 2, foot of C at s = 5.
const std::vector<Vec2> kRect = {{0, 0}, {10, 0}, {10, 4}, {0, 4}};
const Vec2 kRectC(5, 2);

// Sticking success (M1-M4). Corner at q = (4,0), jaw body towards the foot, tilted 10 deg:
// j = (cos 10, -sin 10), w = 4, mu = 0.7. D = 1 <= mu r = 1.4: sticks. Push line:
// (C - q).j = (1,2).j = 0.985 - 0.347 > 0: the jaw side lags, e0 turns onto the jaw. Pivot
// reach 4 about q: (0,0) is behind (x < 0), (10,0) is 6 away: e0 lies flush after 10 deg.
// Jaw covers [4, 8] of e0 (t = 4), foot 5 inside (4, min(8, 10)): success, no slip. The
// default model's sticking slide (kStickSlide r theta = 1.5 x 2 x 10 deg = 0.524) widens the
// placements to [4, 4.524] (the jaw moves towards the foot, still short of it); the paper
// keeps t = 4.
TEST(PushTest, StickingCornerAlignsContactedEdge) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({4, 0}, Dir(-10 * kDeg)), 4.0, 0.7);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kCornerOnEdge);
  ASSERT_EQ(r.contact.edge, 0);
  ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
  EXPECT_FALSE(r.push.slip);
  EXPECT_FALSE(r.push.jaw.slip);
  EXPECT_EQ(r.push.jaw.edge, 0);
  EXPECT_EQ(r.push.second_vertex, -1);
  EXPECT_NEAR(r.push.jaw.t_lo, 4.0, kTol);
  EXPECT_NEAR(r.push.jaw.t_hi, 4.0 + 1.5 * 2 * 10 * kDeg, kTol);
  const PushRun paper = EvaluateModel(part, CornerGrasp({4, 0}, Dir(-10 * kDeg)), 4.0, 0.7,
                                      MechanicsModel::kPaper);
  ASSERT_TRUE(paper.push.ok) << ToString(paper.push.failure);
  EXPECT_NEAR(paper.push.jaw.t_lo, 4.0, kTol);
  EXPECT_NEAR(paper.push.jaw.t_hi, 4.0, kTol);
  EXPECT_NEAR(r.push.jaw.contact_lo, 0.0, kTol);
  EXPECT_NEAR(r.push.jaw.contact_hi, 10.0, kTol);
  EXPECT_NEAR((r.push.jaw.o_P - Vec2(0, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR((r.push.jaw.u_P - Vec2(1, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR(r.push.foot_s, 5.0, kTol);
  EXPECT_NEAR(r.push.r, 2.0, kTol);
  EXPECT_NEAR(r.push.stick_lo, 3.6, kTol);
  EXPECT_NEAR(r.push.stick_hi, 6.4, kTol);
  EXPECT_NEAR(r.push.pivot_angle, 10 * kDeg, 1e-12);
}

// Mirror image: corner at (6,0), jaw body towards -x (towards the foot), tilted 10 deg down.
// Jaw covers [2, 6] of e0: t = 2, foot 5 inside. The default's sticking slide moves the jaw
// towards the foot (-x here): t in [2 - 0.524, 2].
TEST(PushTest, StickingCornerMirrored) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({6, 0}, Dir(190 * kDeg)), 4.0, 0.7);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kCornerOnEdge);
  ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
  EXPECT_NEAR(r.push.jaw.t_lo, 2.0 - 1.5 * 2 * 10 * kDeg, kTol);
  EXPECT_NEAR(r.push.jaw.t_hi, 2.0, kTol);
  const PushRun paper = EvaluateModel(part, CornerGrasp({6, 0}, Dir(190 * kDeg)), 4.0, 0.7,
                                      MechanicsModel::kPaper);
  EXPECT_NEAR(paper.push.jaw.t_lo, 2.0, kTol);
  EXPECT_NEAR(paper.push.jaw.t_hi, 2.0, kTol);
}

// Sticking slide (default model) reaching a step. The rectangle with a step down at x = 8.2:
// e0 runs from (0,0) to (8.2,0), then the outline drops to (8.2,-1) (below e0's line: towards
// the jaw). Corner at (4,0), tilted 10 deg, w = 4: the pivot about q sweeps radius 4, so the
// jaw lies flush on [4, 8] and never reaches the step at 8.2 (paper: success, t = 4). The
// default's slide of up to 1.5 x 2 x 10 deg = 0.524 carries the far end to 8.524 > 8.2: the
// step's face (s = 4.2 from q, heights 0..1) meets M5's quadrilateral (s <= 4.524, h <=
// min(4 sin 10 deg = 0.69, s tan 10 deg)): slip_obstructed.
TEST(PushTest, StickingSlideReachesAStep) {
  const std::vector<Vec2> step = {{0, 0}, {8.2, 0}, {8.2, -1}, {10, -1}, {10, 4}, {0, 4}};
  const PerturbedPart part = MakePart(step, kRectC);
  const Grasp g = CornerGrasp({4, 0}, Dir(-10 * kDeg));
  const PushRun p = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kPaper);
  const PushRun d = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kDefault);
  ASSERT_EQ(p.contact.kind, FirstContact::Kind::kCornerOnEdge);
  ASSERT_EQ(p.contact.edge, 0);
  ASSERT_TRUE(p.push.ok) << ToString(p.push.failure);
  EXPECT_FALSE(p.push.slip);
  EXPECT_NEAR(p.push.jaw.t_lo, 4.0, kTol);
  EXPECT_NEAR(p.push.jaw.t_hi, 4.0, kTol);
  EXPECT_EQ(d.push.failure, PushFailure::kSlipObstructed) << ToString(d.push.failure);
  // Moving the step to x = 8.6 (beyond 8.524) clears the slide: the default succeeds.
  const std::vector<Vec2> far = {{0, 0}, {8.6, 0}, {8.6, -1}, {10, -1}, {10, 4}, {0, 4}};
  const PushRun d2 = EvaluateModel(MakePart(far, kRectC), g, 4.0, 0.7, MechanicsModel::kDefault);
  ASSERT_TRUE(d2.push.ok) << ToString(d2.push.failure);
  EXPECT_NEAR(d2.push.jaw.t_hi, 4.0 + 1.5 * 2 * 10 * kDeg, kTol);
}

// Sticking slide (default model) reaching the foot of C: the rectangle, C = (5,2) (r = 2),
// corner at (4.1,0), jaw tilted 20 deg, w = 4, mu = 0.7. D = 0.9 <= mu r = 1.4 and tan 20 deg
// = 0.364 < 0.7: sticks; M2: D cos 20 = 0.846 > r sin 20 = 0.684, C on the jaw's side of the
// push line. The pivot (reach 4 about q; (10,0) is 5.9 away) lays e0 flush on [4.1, 8.1], the
// foot 5 inside: the paper succeeds with t = 4.1. The default's slide of up to 1.5 x 2 x 20 deg
// = 1.047 > D = 0.9 can carry the corner past the foot: com_not_covered. (Its quadrilateral
// ends at x = 4.1 + 5.047 = 9.147 < 10: no obstruction.) At 10 deg (slide 0.524 < D) the
// same corner is covered: success with t in [4.1, 4.624].
TEST(PushTest, StickingSlideReachesTheFootOfC) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const Grasp g = CornerGrasp({4.1, 0}, Dir(-20 * kDeg));
  const PushRun p = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kPaper);
  const PushRun d = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kDefault);
  ASSERT_EQ(p.contact.kind, FirstContact::Kind::kCornerOnEdge);
  ASSERT_EQ(p.contact.edge, 0);
  ASSERT_TRUE(p.push.ok) << ToString(p.push.failure);
  EXPECT_FALSE(p.push.slip);
  EXPECT_NEAR(p.push.jaw.t_lo, 4.1, kTol);
  EXPECT_NEAR(p.push.jaw.t_hi, 4.1, kTol);
  EXPECT_EQ(d.push.failure, PushFailure::kComNotCovered) << ToString(d.push.failure);
  EXPECT_NEAR(d.push.jaw.t_hi, 4.1 + 1.5 * 2 * 20 * kDeg, kTol);
  const PushRun d10 =
      EvaluateModel(part, CornerGrasp({4.1, 0}, Dir(-10 * kDeg)), 4.0, 0.7, MechanicsModel::kDefault);
  ASSERT_TRUE(d10.push.ok) << ToString(d10.push.failure);
  EXPECT_NEAR(d10.push.jaw.t_lo, 4.1, kTol);
  EXPECT_NEAR(d10.push.jaw.t_hi, 4.1 + 1.5 * 2 * 10 * kDeg, kTol);
}

// Conservative-slip success with its range (M5). Corner at q = (2,0), otherwise as above:
// D = 3 > mu r = 1.4, so the corner slides towards the foot, no further than the band edge
// at s = 5 - 1.4 = 3.6 (sigma_hi = D - mu r = 1.6). tan 10 = 0.18 < mu: entering the band
// the push line still turns e0 onto the jaw. e0 reaches s = 10 >= 3.6. Nothing lies below
// y = 0, so B is empty. Placements t in [2, 3.6]; foot 5 > max(3.6, 0) and
// 5 < min(2 + 4, 10) = 6 for all of them: success, slip. That is the paper model; the default
// lets the slide run kSlideOvershoot = 0.5 of mu r = 1.4 into the band: t_hi = 5 - 0.7 = 4.3,
// foot 5 > 4.3 still: success over [2, 4.3].
TEST(PushTest, SlipRangeSucceeds) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  for (const MechanicsModel m : {MechanicsModel::kPaper, MechanicsModel::kDefault}) {
    const PushRun r = EvaluateModel(part, CornerGrasp({2, 0}, Dir(-10 * kDeg)), 4.0, 0.7, m);
    ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
    EXPECT_TRUE(r.push.slip);
    EXPECT_TRUE(r.push.jaw.slip);
    EXPECT_EQ(r.push.jaw.edge, 0);
    EXPECT_NEAR(r.push.jaw.t_lo, 2.0, kTol);
    EXPECT_NEAR(r.push.jaw.t_hi, m == MechanicsModel::kPaper ? 3.6 : 4.3, kTol);
    EXPECT_NEAR(r.push.stick_lo, 3.6, kTol);
  }
}

// The rotation sense where the slide may stop (M5 with the slide overshoot). As
// SlipRangeSucceeds but the jaw tilted 25 deg (tan 25 = 0.466 < mu: no rule 2c), r tan 25 =
// 0.933, i.e. r sin 25 = 0.845 against the foot offset d cos 25. The paper's slide stops at the
// band's entry, d = mu r = 1.4: 1.4 cos 25 = 1.269 > 0.845, e0 turns onto the jaw: success
// over [2, 3.6]. The default's slide may stop (1 - kSlideOvershoot) mu r = 0.7 from the foot:
// 0.7 cos 25 = 0.634 < 0.845, there the push line turns the part away: slip-not-guaranteed.
// (At 10 deg, 0.7 cos 10 = 0.689 > 2 sin 10 = 0.347: SlipRangeSucceeds holds in both.)
TEST(PushTest, SlipRotationSenseHoldsWhereTheOvershootStops) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const Grasp g = CornerGrasp({2, 0}, Dir(-25 * kDeg));
  const PushRun p = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kPaper);
  const PushRun d = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kDefault);
  ASSERT_EQ(p.contact.kind, FirstContact::Kind::kCornerOnEdge);
  ASSERT_TRUE(p.push.ok) << ToString(p.push.failure);
  EXPECT_TRUE(p.push.slip);
  EXPECT_NEAR(p.push.jaw.t_lo, 2.0, kTol);
  EXPECT_NEAR(p.push.jaw.t_hi, 3.6, kTol);
  EXPECT_FALSE(d.push.ok);
  EXPECT_TRUE(d.push.slip);
  EXPECT_FALSE(d.push.tilt_slips);
  EXPECT_EQ(d.push.failure, PushFailure::kSlipNotGuaranteed) << ToString(d.push.failure);
  // The boundary: the default passes while 0.7 cos(theta) > 2 sin(theta), tan(theta) < 0.35.
  const double theta_max = std::atan(0.35);
  const PushRun below = EvaluateModel(part, CornerGrasp({2, 0}, Dir(-(theta_max - 0.01))), 4.0,
                                      0.7, MechanicsModel::kDefault);
  const PushRun above = EvaluateModel(part, CornerGrasp({2, 0}, Dir(-(theta_max + 0.01))), 4.0,
                                      0.7, MechanicsModel::kDefault);
  EXPECT_TRUE(below.push.ok) << ToString(below.push.failure);
  EXPECT_EQ(above.push.failure, PushFailure::kSlipNotGuaranteed) << ToString(above.push.failure);
}

// The slide overshoot lengthens the region the slip must find clear (M5, B up to sigma_hi + w
// from q): a verdict it changes. The rectangle with a dip beyond s = 8: v0 (0,0) v1 (8,0)
// v2 (9,-0.3) v3 (10,0) v4 (10,4) v5 (0,4), C = (5,2), mu = 0.7, corner at q = (2,0), jaw
// tilted 10 deg, w = 4. D = 3 > mu r = 1.4 slides. The jaw (q to q + 4 (cos 10, -sin 10),
// ending at x = 5.94) meets nothing else first. B: 0 <= sigma <= sigma_hi + 4, 0 < h <=
// 4 sin 10 = 0.695, h <= sigma tan 10.
//  - paper: sigma_hi = 3 - 1.4 = 1.6, B ends at sigma = 5.6, x = 7.6 < 8 where e1 dips below
//    e0's line: clear; placements [2, 3.6], foot 5 in (3.6, min(t + 4, 8)): success.
//  - default: sigma_hi = 3 - 0.7 = 2.3, B ends at sigma = 6.3, x = 8.3: e1 there has depth
//    0.09 <= min(0.695, 6.3 tan 10 = 1.11): slip-obstructed. (The rotation check passes:
//    0.7 cos 10 = 0.689 > 2 sin 10 = 0.347; the slide ends at x = 4.3 < 8 on e0.)
TEST(PushTest, SlideOvershootReachesAnObstruction) {
  const std::vector<Vec2> dip = {{0, 0}, {8, 0}, {9, -0.3}, {10, 0}, {10, 4}, {0, 4}};
  const PerturbedPart part = MakePart(dip, kRectC);
  const Grasp g = CornerGrasp({2, 0}, Dir(-10 * kDeg));
  const PushRun p = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kPaper);
  const PushRun d = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kDefault);
  ASSERT_EQ(p.contact.kind, FirstContact::Kind::kCornerOnEdge);
  ASSERT_EQ(p.contact.edge, 0);
  ASSERT_TRUE(p.push.ok) << ToString(p.push.failure);
  EXPECT_TRUE(p.push.slip);
  EXPECT_NEAR(p.push.jaw.t_hi, 3.6, kTol);
  EXPECT_EQ(d.push.failure, PushFailure::kSlipObstructed) << ToString(d.push.failure);
  // Without the dip (kRect) the default succeeds over [2, 4.3] (SlipRangeSucceeds).
}

// Slide overshoot (default model). C = (3.9, 2) on the rectangle, corner at (2, 0), jaw tilted
// 10 deg: D = 1.9 > mu r = 1.4, so the corner slides; the paper's slide ends entering the
// sticking band, at s = 3.9 - 1.4 = 2.5, the default's kSlideOvershoot = 0.5 of mu r further,
// at 3.9 - 0.7 = 3.2 (still short of the foot 3.9, which the jaw [t, t + 4] covers).
TEST(PushTest, SlideOvershootIntoTheStickingBand) {
  const PerturbedPart near = MakePart(kRect, {3.9, 2});
  const PushRun p = EvaluateModel(near, CornerGrasp({2, 0}, Dir(-10 * kDeg)), 4.0, 0.7,
                                  MechanicsModel::kPaper);
  const PushRun d = EvaluateModel(near, CornerGrasp({2, 0}, Dir(-10 * kDeg)), 4.0, 0.7,
                                  MechanicsModel::kDefault);
  ASSERT_TRUE(p.push.ok) << ToString(p.push.failure);
  ASSERT_TRUE(d.push.ok) << ToString(d.push.failure);
  EXPECT_NEAR(p.push.jaw.t_hi, 2.5, kTol);
  EXPECT_NEAR(d.push.jaw.t_hi, 3.2, kTol);
}

// Same, corner at q = (0.5,0): D = 4.5, range t in [0.5, 3.1]; at t = 0.5 the jaw covers
// [0.5, 4.5], which misses the foot at 5: kSlipRangeFails. (With zero slip the same corner
// would not even stick.)
TEST(PushTest, SlipRangeFailsWhenStartTooFarFromFoot) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({0.5, 0}, Dir(-10 * kDeg)), 4.0, 0.7);
  EXPECT_FALSE(r.push.ok);
  EXPECT_EQ(r.push.failure, PushFailure::kSlipRangeFails) << ToString(r.push.failure);
  EXPECT_TRUE(r.push.slip);
}

// Rotates away (Fig. 4 right): corner at (6,0), jaw body towards +x, away from the foot at
// 5: D = -1, |D| <= 1.4 sticks, and the lagging C side is the side without jaw.
TEST(PushTest, StickingCornerWithJawAwayFromComRotatesAway) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({6, 0}, Dir(-10 * kDeg)), 4.0, 0.7);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kCornerOnEdge);
  EXPECT_EQ(r.push.failure, PushFailure::kRotatesAway) << ToString(r.push.failure);
}

// Fig. 4 centre: sticking, foot on the jaw side, but C on the other side of the push line.
// q = (4,0), tilt 30 deg: D = 1 <= 1.4 sticks; (C - q).j = 1 cos 30 - 2 sin 30 = -0.13 < 0.
TEST(PushTest, StickingCornerPushLineOnWrongSideOfCom) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({4, 0}, Dir(-30 * kDeg)), 4.0, 0.7);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kCornerOnEdge);
  EXPECT_EQ(r.push.failure, PushFailure::kRotatesAway) << ToString(r.push.failure);
}

// Fig. 4 left: outside the friction cone, pushing away from C. q = (8,0), jaw body towards
// +x: D = -3, |D| > 1.4: the contact slides and the edge lifts off the jaw.
TEST(PushTest, SlidingCornerPushingAwayFromComFails) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({8, 0}, Dir(-10 * kDeg)), 4.0, 0.7);
  EXPECT_EQ(r.push.failure, PushFailure::kSlipsAwayFromCom) << ToString(r.push.failure);
}

// C not covered: q = (3.7,0), w = 1. D = 1.3 <= 1.4 sticks, push line (1.3,2).j > 0; after
// the pivot the jaw covers [3.7, 4.7] and the foot 5 lies beyond it.
TEST(PushTest, AlignedButComNotCovered) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({3.7, 0}, Dir(-10 * kDeg)), 1.0, 0.7);
  EXPECT_EQ(r.push.failure, PushFailure::kComNotCovered) << ToString(r.push.failure);
  EXPECT_FALSE(r.push.slip);
}

// Slip needs tan(theta) < mu: q = (2,0) slides (D = 3 > 1.4) but at 40 deg, tan = 0.84 >
// 0.7, so on entering the sticking band the push line could turn e0 away again.
TEST(PushTest, SlipAtSteepAngleNotGuaranteed) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({2, 0}, Dir(-40 * kDeg)), 4.0, 0.7);
  EXPECT_EQ(r.push.failure, PushFailure::kSlipNotGuaranteed) << ToString(r.push.failure);
}

// mu = 0: the friction cone is the normal alone. The corner at (4,0) (D = 1 > 0) slides and
// may reach the foot, where the torque vanishes before alignment: no slip push can be
// vouched for. A flush contact needs no friction: the square's bottom edge with C's foot
// inside the contact section succeeds.
TEST(PushTest, ZeroFriction) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const PushRun r = Evaluate(part, CornerGrasp({4, 0}, Dir(-10 * kDeg)), 4.0, 0.0);
  EXPECT_FALSE(r.push.ok);
  EXPECT_EQ(r.push.failure, PushFailure::kSlipNotGuaranteed) << ToString(r.push.failure);

  // Flush: a = (0,1), p = (3,-1), side -1 -> d = (1,0), jaw x in [3, 7] on e0: t = 3.
  Grasp g;
  g.p_P = {3, -1};
  g.a_P = {0, 1};
  g.side = -1;
  const PushRun f = Evaluate(part, g, 4.0, 0.0);
  ASSERT_EQ(f.contact.kind, FirstContact::Kind::kFlush);
  ASSERT_TRUE(f.push.ok) << ToString(f.push.failure);
  EXPECT_NEAR(f.push.jaw.t_lo, 3.0, kTol);
  EXPECT_NEAR(f.push.jaw.t_hi, 3.0, kTol);
  EXPECT_EQ(f.push.jaw.edge, 0);
  EXPECT_FALSE(f.push.slip);

  // Flush with the foot outside: jaw x in [6, 10] misses the foot at 5.
  g.p_P = {6, -1};
  EXPECT_EQ(Evaluate(part, g, 4.0, 0.7).push.failure, PushFailure::kComNotCovered);
}

// Vertex-on-face pivot (M3). Downward-pointing pentagon v0 (0,0) v1 (4,1) v2 (4,5)
// v3 (-4,5) v4 (-4,1), C = (1,3). a = (0,1), p = (-1,-3), side -1 -> d = (1,0), w = 4: face
// x in [-1, 3]; the apex v0 has u = 1, travel 3. l = (C - v0).d = 1 > 0: C side +x,
// reach 4 - 1 = 3. h = 3, |l| = 1 <= 0.7 * 3 = 2.1: sticks. C-side adjacent edge e0 towards
// (4,1), theta = atan(1/4) = 14.04 deg; nothing else within 3 of v0. Final cone about e0's
// normal n = (-1,4)/sqrt17: l_f = (1,3).(4,1)/sqrt17 = 1.698, h_f = (1,3).(-1,4)/sqrt17 =
// 2.668, 1.698 <= 0.7 * 2.668 = 1.868: still sticking, the pivot is exact. Jaw on e0
// covers sigma in [-(4 - 3), 3] = [-1, 3] from v0: t = -1; foot 1.698 in (0, min(3, 4.123)).
TEST(PushTest, VertexOnFacePivotsOntoComSideEdge) {
  const std::vector<Vec2> pent = {{0, 0}, {4, 1}, {4, 5}, {-4, 5}, {-4, 1}};
  const PerturbedPart part = MakePart(pent, {1, 3});
  Grasp g;
  g.p_P = {-1, -3};
  g.a_P = {0, 1};
  g.side = -1;
  const PushRun r = Evaluate(part, g, 4.0, 0.7);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kVertexOnFace);
  ASSERT_EQ(r.contact.vertex, 0);
  ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
  EXPECT_FALSE(r.push.slip);
  EXPECT_EQ(r.push.jaw.edge, 0);
  EXPECT_EQ(r.push.aligned_edge, 0);
  EXPECT_NEAR(r.push.jaw.t_lo, -1.0, kTol);
  EXPECT_NEAR(r.push.jaw.t_hi, -1.0, kTol);
  EXPECT_NEAR(r.push.jaw.contact_hi, std::sqrt(17.0), kTol);
  EXPECT_NEAR(r.push.foot_s, 7 / std::sqrt(17.0), kTol);
  EXPECT_NEAR(r.push.pivot_angle, std::atan(0.25), 1e-12);

  // C on the other side (C = (-1,3)): the pivot goes onto e4 (towards (-4,1)), reach 1.
  // Edge e4 runs v4 -> v0, so in its s coordinate v0 is at sqrt17 and the jaw, covering
  // sigma in [-(4 - 1), 1] from v0 towards v4, covers s in [sqrt17 - 1, sqrt17 + 3]; the foot
  // of C at s = sqrt17 - 1.698 = 2.425 is outside: kComNotCovered (reach too short).
  const PerturbedPart left = MakePart(pent, {-1, 3});
  const PushRun rl = Evaluate(left, g, 4.0, 0.7);
  EXPECT_EQ(rl.push.failure, PushFailure::kComNotCovered) << ToString(rl.push.failure);
  EXPECT_EQ(rl.push.aligned_edge, 4);
  EXPECT_NEAR(rl.push.jaw.t_lo, std::sqrt(17.0) - 1, kTol);
}

// Vertex-on-face that starts sticking but would slip before alignment (M3 -> M5). Same
// pentagon, C = (1.9,3): |l| = 1.9 <= 2.1 sticks at first, but about e0's normal
// l_f = (7.6 + 3)/sqrt17 = 2.571 > 0.7 h_f = 0.7 (12 - 1.9)/sqrt17 = 1.715. Slip analysis on
// e0: sigma_f = 2.571, r = 2.450, sigma_hi = 2.571 - 1.715 = 0.856; entry offset
// min(2.571, 1.715) cos > r sin (1.664 > 0.594); e0 long enough; e4 lies inside e0's line,
// B empty. Range sigma in [-1, 0.856] = t; foot 2.571 in (0.856, min(-1 + 4, 4.123)). That is
// the paper model; the default's slide may run kSlideOvershoot = 0.5 of mu h_f further:
// sigma_hi = 2.571 - 0.857 = 1.714 (10.6 / sqrt17 - 0.35 * 10.1 / sqrt17), and its rotation
// check at that closer stop still passes (0.857 cos 14.04 = 0.832 > 0.594); foot 2.571 in
// (1.714, 3).
TEST(PushTest, VertexOnFaceLosingStickBecomesSlipRange) {
  const std::vector<Vec2> pent = {{0, 0}, {4, 1}, {4, 5}, {-4, 5}, {-4, 1}};
  const PerturbedPart part = MakePart(pent, {1.9, 3});
  Grasp g;
  g.p_P = {-1, -3};
  g.a_P = {0, 1};
  g.side = -1;
  const PushRun r = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kPaper);
  ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
  EXPECT_TRUE(r.push.slip);
  EXPECT_EQ(r.push.jaw.edge, 0);
  const double s17 = std::sqrt(17.0);
  const PushRun d = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kDefault);
  ASSERT_TRUE(d.push.ok) << ToString(d.push.failure);
  EXPECT_NEAR(d.push.jaw.t_hi, 10.6 / s17 - 0.35 * 10.1 / s17, kTol);
  const double sig_hi = 10.6 / s17 - 0.7 * 10.1 / s17;
  EXPECT_NEAR(r.push.jaw.t_lo, -1.0, kTol);
  EXPECT_NEAR(r.push.jaw.t_hi, sig_hi, kTol);
}

// Vertex-on-face with both adjacent edges leaving towards C's side: v0 (0,0) v1 (4,0.5)
// v2 (4,3) v3 (1,2), C = (2.5,1.5), same jaw as above (face x in [-1,3], u = 1, reach 3),
// mu = 3. l = 2.5 <= 3 * 1.5 sticks. e0 (towards v1) is at atan(0.5/4) = 7.1 deg, e3's end
// v3 at atan(2/1) = 63.4 deg: e0 comes down first. Final cone about e0's normal:
// l_f = (10 + 0.75)/4.031 = 2.667 <= 3 * (6 - 1.25)/4.031 = 3.535: exact pivot, jaw on e0
// over sigma in [-1, 3] (t = -1), foot 2.667 inside (0, min(3, 4.031)).
TEST(PushTest, VertexOnFaceBothEdgesOnComSidePicksLowerEdge) {
  const PerturbedPart part = MakePart({{0, 0}, {4, 0.5}, {4, 3}, {1, 2}}, {2.5, 1.5});
  Grasp g;
  g.p_P = {-1, -3};
  g.a_P = {0, 1};
  g.side = -1;
  const PushRun r = Evaluate(part, g, 4.0, 3.0);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kVertexOnFace);
  ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
  EXPECT_FALSE(r.push.slip);
  EXPECT_EQ(r.push.jaw.edge, 0);
  EXPECT_NEAR(r.push.jaw.t_lo, -1.0, kTol);
  EXPECT_NEAR(r.push.pivot_angle, std::atan2(0.5, 4.0), 1e-12);
  EXPECT_NEAR(r.push.foot_s, 10.75 / std::hypot(4.0, 0.5), kTol);
}

// Vertex-on-face with C exactly ahead of the vertex: no rotation sense.
TEST(PushTest, VertexOnFaceComOnPushLine) {
  const std::vector<Vec2> pent = {{0, 0}, {4, 1}, {4, 5}, {-4, 5}, {-4, 1}};
  const PerturbedPart part = MakePart(pent, {0, 3});
  Grasp g;
  g.p_P = {-1, -3};
  g.a_P = {0, 1};
  g.side = -1;
  EXPECT_EQ(Evaluate(part, g, 4.0, 0.7).push.failure, PushFailure::kComOnPushLine);
}

// Non-convex part with a dip: v0 (0,0) v1 (3,0) v2 (4,-0.3) v3 (6,0) v4 (6,4) v5 (0,4);
// v1 is reflex. Corner at q = (1,0) on e0, jaw towards +x tilted 10 deg, w = 4, mu = 1.
const std::vector<Vec2> kDip = {{0, 0}, {3, 0}, {4, -0.3}, {6, 0}, {6, 4}, {0, 4}};

// Second-vertex contact (M3). C = (2.5,2): D = 1.5 <= mu r = 2 sticks; push line
// (1.5,2).j = 1.477 - 0.347 > 0. In the pivot frame v2 - q = (3,-0.3) has x = 3.006,
// y = 0.226: angle 4.3 deg < 10 deg, within reach (3.015 <= 4): the jaw comes to rest on q
// and v2. Line q -> v2, g = (3,-0.3)/3.015, part on its left: o = q, contact [0, 3.015],
// t = 0; foot (1.5,2).g = 3.9/3.015 = 1.2935 inside: success, second_vertex = 2.
TEST(PushTest, SecondVertexContactOnNonConvexPart) {
  const PerturbedPart part = MakePart(kDip, {2.5, 2});
  const PushRun r = Evaluate(part, CornerGrasp({1, 0}, Dir(-10 * kDeg)), 4.0, 1.0);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kCornerOnEdge);
  ASSERT_EQ(r.contact.edge, 0);
  ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
  EXPECT_EQ(r.push.second_vertex, 2);
  EXPECT_EQ(r.push.jaw.edge, -1);
  EXPECT_FALSE(r.push.slip);
  const double len = std::hypot(3.0, 0.3);
  EXPECT_NEAR((r.push.jaw.o_P - Vec2(1, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR((r.push.jaw.u_P - Vec2(3, -0.3) / len).norm(), 0.0, kTol);
  EXPECT_NEAR(r.push.jaw.contact_lo, 0.0, kTol);
  EXPECT_NEAR(r.push.jaw.contact_hi, len, kTol);
  EXPECT_NEAR(r.push.jaw.t_lo, 0.0, kTol);
  EXPECT_NEAR(r.push.foot_s, 3.9 / len, kTol);
  EXPECT_NEAR(r.push.pivot_angle, std::atan2(0.226, 3.006), 1e-3);

  // C = (4.5,2), mu = 2: D = 3.5 <= 4 sticks; the foot on q -> v2 is (10.5 - 0.6)/3.015 =
  // 3.28 > 3.015: beyond the second contact, kComNotCovered.
  const PerturbedPart far = MakePart(kDip, {4.5, 2});
  const PushRun rf = Evaluate(far, CornerGrasp({1, 0}, Dir(-10 * kDeg)), 4.0, 2.0);
  EXPECT_EQ(rf.push.failure, PushFailure::kComNotCovered) << ToString(rf.push.failure);
  EXPECT_EQ(rf.push.second_vertex, 2);
}

// Slip obstructed (M5). C = (2.5,2), mu = 0.5, q = (0.2,0): D = 2.3 > mu r = 1 slides,
// sigma_hi = 1.3, B spans s in [0.2, 5.5] below e0 up to height 4 sin 10 = 0.69 and the
// 10 deg line from q: v2 at s = 4 has depth 0.3 <= min(0.69, 3.8 tan 10 = 0.67): it could
// touch the jaw on the way, so the slip push cannot be vouched for.
TEST(PushTest, SlipObstructedByDip) {
  const PerturbedPart part = MakePart(kDip, {2.5, 2});
  const PushRun r = Evaluate(part, CornerGrasp({0.2, 0}, Dir(-10 * kDeg)), 4.0, 0.5);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kCornerOnEdge);
  EXPECT_EQ(r.push.failure, PushFailure::kSlipObstructed) << ToString(r.push.failure);
}

// Slip leaves the edge: C = (4.5,2), mu = 0.5, q = (0.2,0): D = 4.3, the corner may slide to
// s = 0.2 + 3.3 = 3.5, past e0's end at 3.
TEST(PushTest, SlipLeavesEdge) {
  const PerturbedPart part = MakePart(kDip, {4.5, 2});
  const PushRun r = Evaluate(part, CornerGrasp({0.2, 0}, Dir(-10 * kDeg)), 4.0, 0.5);
  EXPECT_EQ(r.push.failure, PushFailure::kSlipLeavesEdge) << ToString(r.push.failure);
}

// Far end meets an edge during the pivot (M3). v0 (0,0) v1 (3,0) v2 (5,-1) v3 (6,-1)
// v4 (6,4) v5 (0,4), q = (1,0), w = 3, tilt 10 deg. Within reach 3 of q: no vertex (v2 is
// 4.12 away); e1 crosses the circle at p2 = (3.961,-0.481), 9.2 deg below the edge line,
// before e0 at 10 deg: the jaw's far corner lands on e1. The jaw (g = (2.961,-0.481)/3) and
// e1 (slope -1/2) differ by 26.57 - 9.22 = 17.35 deg, tan = 0.312.
//  - mu = 0.7, C = (2,2): D = 1 <= 1.4 sticks, push line (1,2).j = 0.985 - 0.347 > 0;
//    0.312 <= 0.7 so the far corner pushes like a vertex: rest on q and p2, o = q, contact
//    [0, 3], t = 0, foot (1,2).g = (2.961 - 0.962)/3 = 0.666 inside: success.
//  - mu = 0.2, C = (1.38,2): D/r = 0.19 <= 0.2 sticks, D/r > tan 10 = 0.176 so the push
//    line is right; 0.312 > 0.2: the far corner would slide down e1: kFarEndContact.
TEST(PushTest, FarEndContact) {
  const std::vector<Vec2> v = {{0, 0}, {3, 0}, {5, -1}, {6, -1}, {6, 4}, {0, 4}};
  const PerturbedPart part = MakePart(v, {2, 2});
  const PushRun r = Evaluate(part, CornerGrasp({1, 0}, Dir(-10 * kDeg)), 3.0, 0.7);
  ASSERT_EQ(r.contact.kind, FirstContact::Kind::kCornerOnEdge);
  ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
  EXPECT_EQ(r.push.far_end_edge, 1);
  EXPECT_EQ(r.push.second_vertex, -1);
  EXPECT_EQ(r.push.jaw.edge, -1);
  EXPECT_NEAR((r.push.jaw.o_P - Vec2(1, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR(r.push.jaw.contact_lo, 0.0, kTol);
  EXPECT_NEAR(r.push.jaw.contact_hi, 3.0, kTol);
  EXPECT_NEAR(r.push.jaw.t_lo, 0.0, kTol);
  const double t = (-8 + std::sqrt(164.0)) / 10;  // e1 parameter of p2: 5t^2 + 8t - 5 = 0
  const Vec2 p2 = Vec2(3, 0) + t * Vec2(2, -1);
  EXPECT_NEAR((r.push.jaw.u_P - (p2 - Vec2(1, 0)) / 3).norm(), 0.0, 1e-9);
  EXPECT_NEAR(r.push.foot_s, Vec2(1, 2).dot(p2 - Vec2(1, 0)) / 3, 1e-9);

  const PerturbedPart steep = MakePart(v, {1.38, 2});
  const PushRun rs = Evaluate(steep, CornerGrasp({1, 0}, Dir(-10 * kDeg)), 3.0, 0.2);
  EXPECT_EQ(rs.push.failure, PushFailure::kFarEndContact) << ToString(rs.push.failure);
  EXPECT_EQ(rs.push.far_end_edge, 1);
}

// No contact: the jaw misses.
TEST(PushTest, NoContact) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  Grasp g;
  g.p_P = {20, -1};
  g.a_P = {0, 1};
  g.side = -1;
  const PushRun r = Evaluate(part, g, 4.0, 0.7);
  EXPECT_EQ(r.contact.kind, FirstContact::Kind::kNone);
  EXPECT_EQ(r.push.failure, PushFailure::kNoContact);
  EXPECT_FALSE(r.push.ok);
}

// U-channel: C = (3, 2) lies in the gap, outside the polygon. A jaw on the arm tips' line
// (both tops flush at y = 4) spans the gap and rests on both arm tops: the contact section of
// one edge cannot hold C's foot, so pushing on the left arm top alone fails (C's foot at x = 3
// is beyond that edge), and pushing the base from below succeeds.
TEST(PushTest, UChannelComOutsidePolygon) {
  const std::vector<Vec2> u = {{0, 0}, {6, 0}, {6, 4}, {5, 4}, {5, 1}, {1, 1}, {1, 4}, {0, 4}};
  const PerturbedPart part = MakePart(u, {3, 2});
  Grasp top;
  top.p_P = {0, 6};
  top.a_P = {0, -1};
  top.side = +1;  // d = (1,0): jaw x in [0, 6]
  const PushRun rt = Evaluate(part, top, 6.0, 0.7);
  ASSERT_EQ(rt.contact.kind, FirstContact::Kind::kFlush);
  EXPECT_EQ(rt.push.failure, PushFailure::kComNotCovered);
  Grasp bottom;
  bottom.p_P = {1, -1};
  bottom.a_P = {0, 1};
  bottom.side = -1;  // d = (1,0): jaw x in [1, 5] on the base e0
  const PushRun rb = Evaluate(part, bottom, 4.0, 0.7);
  ASSERT_TRUE(rb.push.ok) << ToString(rb.push.failure);
  EXPECT_NEAR(rb.push.jaw.t_lo, 1.0, kTol);
}

// ---------------------------------------------------------------------------------------
// Invariance: a rigid motion plus uniform scaling of part, C, grasp and w maps every
// outcome to the same kind / failure / indices and transforms the positions consistently.

struct Case {
  PerturbedPart part;
  Grasp grasp;
  double w;
  double mu;
};

Case RandomCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  Case c;
  const int n = 4 + static_cast<int>(unit(rng) * 20);
  for (int i = 0; i < n; ++i) {
    const double ang = 2 * std::numbers::pi * (i + 0.2 + 0.6 * unit(rng)) / n;
    const double rad = 0.5 + unit(rng);  // star-shaped about 0: simple, CCW, often non-convex
    c.part.v_P.emplace_back(rad * std::cos(ang), rad * std::sin(ang));
  }
  c.part.p_PC = Vec2(0.3 * (unit(rng) - 0.5), 0.3 * (unit(rng) - 0.5));
  const size_t e = static_cast<size_t>(unit(rng) * n) % static_cast<size_t>(n);
  const Vec2 va = c.part.v_P[e], vb = c.part.v_P[(e + 1) % static_cast<size_t>(n)];
  const Vec2 p = va + (0.1 + 0.8 * unit(rng)) * (vb - va);
  const Vec2 n_in = LeftPerp((vb - va).normalized());
  const double phi = (unit(rng) - 0.5) * 30 * kDeg;
  c.grasp.a_P = Vec2(std::cos(phi) * n_in.x() - std::sin(phi) * n_in.y(),
                     std::sin(phi) * n_in.x() + std::cos(phi) * n_in.y());
  c.grasp.side = unit(rng) < 0.5 ? -1 : +1;
  c.grasp.p_P = p;
  c.grasp.phi = phi;
  c.w = 0.2 + 1.0 * unit(rng);
  c.mu = unit(rng) < 0.1 ? 0.0 : 1.2 * unit(rng);
  return c;
}

TEST(PushTest, InvariantUnderRotationTranslationScaling) {
  std::mt19937_64 rng(7031);
  std::uniform_real_distribution<double> unit(0, 1);
  std::map<std::string, int> seen;
  int ok = 0, slip_ok = 0, two_point = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const Case c = RandomCase(rng);
    const double rot = 2 * std::numbers::pi * unit(rng);
    const double scale = 0.01 + 50 * unit(rng);
    const Vec2 shift(100 * (unit(rng) - 0.5), 100 * (unit(rng) - 0.5));
    Mat2 R;
    R << std::cos(rot), -std::sin(rot), std::sin(rot), std::cos(rot);
    const auto T = [&](const Vec2& x) -> Vec2 { return scale * (R * x) + shift; };
    Case t = c;
    for (Vec2& v : t.part.v_P) v = T(v);
    t.part.p_PC = T(c.part.p_PC);
    t.grasp.p_P = T(c.grasp.p_P);
    t.grasp.a_P = R * c.grasp.a_P;
    t.w = scale * c.w;

    const PushRun a = Evaluate(c.part, c.grasp, c.w, c.mu);
    const PushRun b = Evaluate(t.part, t.grasp, t.w, t.mu);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ASSERT_EQ(a.contact.kind, b.contact.kind);
    EXPECT_EQ(a.contact.edge, b.contact.edge);
    EXPECT_EQ(a.contact.vertex, b.contact.vertex);
    EXPECT_NEAR(scale * a.contact.travel, b.contact.travel, 1e-9 * scale);
    EXPECT_NEAR(scale * a.contact.u, b.contact.u, 1e-9 * scale);
    ASSERT_EQ(a.push.failure, b.push.failure)
        << ToString(a.push.failure) << " vs " << ToString(b.push.failure);
    EXPECT_EQ(a.push.ok, b.push.ok);
    EXPECT_EQ(a.push.slip, b.push.slip);
    EXPECT_EQ(a.push.second_vertex, b.push.second_vertex);
    EXPECT_EQ(a.push.aligned_edge, b.push.aligned_edge);
    EXPECT_NEAR(a.push.pivot_angle, b.push.pivot_angle, 1e-9);
    ++seen[ToString(a.push.failure)];
    if (!a.push.ok) continue;
    ++ok;
    if (a.push.slip) ++slip_ok;
    if (a.push.second_vertex >= 0) ++two_point;
    EXPECT_EQ(a.push.jaw.edge, b.push.jaw.edge);
    EXPECT_EQ(a.push.jaw.slip, b.push.jaw.slip);
    EXPECT_NEAR((T(a.push.jaw.o_P) - b.push.jaw.o_P).norm(), 0.0, 1e-9 * scale);
    EXPECT_NEAR((R * a.push.jaw.u_P - b.push.jaw.u_P).norm(), 0.0, 1e-9);
    EXPECT_NEAR(scale * a.push.jaw.t_lo, b.push.jaw.t_lo, 1e-9 * scale);
    EXPECT_NEAR(scale * a.push.jaw.t_hi, b.push.jaw.t_hi, 1e-9 * scale);
    EXPECT_NEAR(scale * a.push.jaw.contact_lo, b.push.jaw.contact_lo, 1e-9 * scale);
    EXPECT_NEAR(scale * a.push.jaw.contact_hi, b.push.jaw.contact_hi, 1e-9 * scale);
    EXPECT_NEAR(scale * a.push.foot_s, b.push.foot_s, 1e-9 * scale);
  }
  // The random cases must exercise the interesting branches, or the test proves little.
  std::string summary;
  for (const auto& [name, count] : seen) summary += name + "=" + std::to_string(count) + " ";
  EXPECT_GT(ok, 30) << summary;
  EXPECT_GT(slip_ok, 5) << summary;
  EXPECT_GT(seen["rotates-away"], 5) << summary;
  EXPECT_GT(seen["com-not-covered"] + seen["slip-range-fails"], 5) << summary;
  RecordProperty("outcomes", summary);
  (void)two_point;
}

// Mirror invariance: reflecting x -> -x reverses the orientation, so the mirrored part lists
// the vertices in reverse (vertex k' = n - 1 - k, edge e' = n - 2 - e mod n, running the
// other way) and the jaw extends to the other side (side' = -side). Outcome kinds, failures
// and mapped indices must agree; placements map s -> L - s on an edge (t' = L - t - w) and
// s -> -s on a two-point line (t' = -t - w).
TEST(PushTest, InvariantUnderMirroring) {
  std::mt19937_64 rng(5150);
  int ok = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const Case c = RandomCase(rng);
    const int n = static_cast<int>(c.part.v_P.size());
    const auto mirror = [](const Vec2& x) { return Vec2(-x.x(), x.y()); };
    Case m = c;
    for (int k = 0; k < n; ++k) {
      m.part.v_P[static_cast<size_t>(k)] = mirror(c.part.v_P[static_cast<size_t>(n - 1 - k)]);
    }
    m.part.p_PC = mirror(c.part.p_PC);
    m.grasp.p_P = mirror(c.grasp.p_P);
    m.grasp.a_P = mirror(c.grasp.a_P);
    m.grasp.side = -c.grasp.side;
    const auto vmap = [n](int k) { return k < 0 ? -1 : n - 1 - k; };
    const auto emap = [n](int e) { return e < 0 ? -1 : ((n - 2 - e) % n + n) % n; };
    const PushRun a = Evaluate(c.part, c.grasp, c.w, c.mu);
    const PushRun b = Evaluate(m.part, m.grasp, m.w, m.mu);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ASSERT_EQ(a.contact.kind, b.contact.kind);
    EXPECT_EQ(emap(a.contact.edge), b.contact.edge);
    EXPECT_EQ(vmap(a.contact.vertex), b.contact.vertex);
    EXPECT_NEAR(a.contact.travel, b.contact.travel, 1e-9);
    ASSERT_EQ(a.push.failure, b.push.failure)
        << ToString(a.push.failure) << " vs " << ToString(b.push.failure);
    EXPECT_EQ(a.push.slip, b.push.slip);
    EXPECT_EQ(vmap(a.push.second_vertex), b.push.second_vertex);
    EXPECT_EQ(emap(a.push.far_end_edge), b.push.far_end_edge);
    if (!a.push.ok) continue;
    ++ok;
    EXPECT_EQ(emap(a.push.jaw.edge), b.push.jaw.edge);
    const double w = c.w;
    if (a.push.jaw.edge >= 0) {
      const double len = a.push.jaw.contact_hi;
      EXPECT_NEAR(b.push.jaw.contact_hi, len, 1e-9);
      EXPECT_NEAR(b.push.jaw.t_lo, len - a.push.jaw.t_hi - w, 1e-9);
      EXPECT_NEAR(b.push.jaw.t_hi, len - a.push.jaw.t_lo - w, 1e-9);
    } else {
      EXPECT_NEAR((b.push.jaw.o_P - mirror(a.push.jaw.o_P)).norm(), 0.0, 1e-9);
      EXPECT_NEAR((b.push.jaw.u_P + mirror(a.push.jaw.u_P)).norm(), 0.0, 1e-9);
      EXPECT_NEAR(b.push.jaw.t_lo, -a.push.jaw.t_hi - w, 1e-9);
      EXPECT_NEAR(b.push.jaw.contact_lo, -a.push.jaw.contact_hi, 1e-9);
      EXPECT_NEAR(b.push.jaw.contact_hi, -a.push.jaw.contact_lo, 1e-9);
    }
  }
  EXPECT_GT(ok, 30);
}

// Every successful push's aligned jaw is consistent: the part lies on the left of u_P near
// the support (support endpoints are polygon boundary points on the line), the placement
// range is ordered, and C's foot is inside every placement's support.
TEST(PushTest, SuccessfulOutcomesAreSelfConsistent) {
  std::mt19937_64 rng(99173);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Case c = RandomCase(rng);
    const PushRun r = Evaluate(c.part, c.grasp, c.w, c.mu);
    if (!r.push.ok) continue;
    ++checked;
    const AlignedJaw& j = r.push.jaw;
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_LE(j.t_lo, j.t_hi);
    EXPECT_LT(j.contact_lo, j.contact_hi);
    EXPECT_NEAR(j.u_P.norm(), 1.0, 1e-12);
    const Vec2 rel = c.part.p_PC - j.o_P;
    EXPECT_GT(Cross(j.u_P, rel), 0.0);  // C on the part side
    const double foot = rel.dot(j.u_P);
    EXPECT_GT(foot, std::max(j.t_hi, j.contact_lo));
    EXPECT_LT(foot, std::min(j.t_lo + c.w, j.contact_hi));
    // No polygon vertex lies strictly on the jaw's side of the line within the jaw's
    // extent for the reported placements (the jaw does not penetrate the part).
    for (const Vec2& v : c.part.v_P) {
      const Vec2 rv = v - j.o_P;
      const double s = rv.dot(j.u_P);
      if (s > j.t_lo + 1e-9 && s < j.t_hi + c.w - 1e-9) {
        EXPECT_GE(Cross(j.u_P, rv), -1e-9 * c.w) << "vertex below the aligned jaw";
      }
    }
    EXPECT_EQ(j.slip, r.push.slip);
    if (j.edge >= 0) {
      EXPECT_NEAR((j.o_P - c.part.v_P[static_cast<size_t>(j.edge)]).norm(), 0.0, 1e-12);
    }
  }
  EXPECT_GT(checked, 100);
}


// Reference for the zero-slip pivot sweep (M3): turn the C-side half of the jaw about q in
// fine steps and find, by direct segment intersection, the first angle at which it meets a
// polygon edge not incident to q; the pivot ends there or when the aligning edge lies flush,
// whichever is first. Push's pivot_angle must agree (to the bisection precision), and its
// verdict must match what was met: a vertex (two-point rest), an edge interior at the far end
// (kFarEndContact), or nothing (flush on the aligning edge).
bool SegmentsIntersect(Vec2 p0, Vec2 p1, Vec2 q0, Vec2 q1) {
  const double d1 = Cross(p1 - p0, q0 - p0), d2 = Cross(p1 - p0, q1 - p0);
  const double d3 = Cross(q1 - q0, p0 - q0), d4 = Cross(q1 - q0, p1 - q0);
  return ((d1 > 0) != (d2 > 0) || d1 == 0 || d2 == 0) &&
         ((d3 > 0) != (d4 > 0) || d3 == 0 || d4 == 0) &&
         std::max(d1, d2) >= 0 && std::min(d1, d2) <= 0 && std::max(d3, d4) >= 0 &&
         std::min(d3, d4) <= 0;
}

TEST(PushTest, PivotAngleMatchesSteppedRotationReference) {
  std::mt19937_64 rng(4242);
  int checked = 0, second_vertex = 0, far_end = 0;
  for (int trial = 0; trial < 4000 && checked < 300; ++trial) {
    const Case c = RandomCase(rng);
    const PushRun r = Evaluate(c.part, c.grasp, c.w, c.mu);
    if (r.contact.kind == FirstContact::Kind::kNone ||
        r.contact.kind == FirstContact::Kind::kFlush || r.push.slip) {
      continue;
    }
    const PushFailure f = r.push.failure;
    if (f != PushFailure::kNone && f != PushFailure::kComNotCovered &&
        f != PushFailure::kFarEndContact) {
      continue;
    }
    const std::vector<Vec2>& v = c.part.v_P;
    const size_t n = v.size();
    const Vec2 d = c.grasp.jaw_dir_P(), a = c.grasp.a_P, q = r.contact.q_P;
    Vec2 j;
    double reach;
    Vec2 target;  // direction of the aligning edge from q
    std::vector<size_t> incident;
    if (r.contact.kind == FirstContact::Kind::kCornerOnEdge) {
      j = r.contact.u > 0.5 * c.w ? Vec2(-d) : d;
      reach = c.w;
      const size_t e = static_cast<size_t>(r.contact.edge);
      const Vec2 e_dir = (v[(e + 1) % n] - v[e]).normalized();
      target = e_dir.dot(j) > 0 ? e_dir : Vec2(-e_dir);
      incident = {e};
    } else {
      const size_t i = static_cast<size_t>(r.contact.vertex);
      const double l = (c.part.p_PC - q).dot(d);
      j = l > 0 ? d : Vec2(-d);
      reach = l > 0 ? c.w - r.contact.u : r.contact.u;
      const Vec2 tp = (v[(i + n - 1) % n] - q).normalized(), tn = (v[(i + 1) % n] - q).normalized();
      const auto angle = [&](Vec2 x) { return std::atan2(x.dot(a), x.dot(j)); };
      const bool p_ok = tp.dot(j) > 0, n_ok = tn.dot(j) > 0;
      target = (n_ok && (!p_ok || angle(tn) < angle(tp))) ? tn : tp;
      incident = {(i + n - 1) % n, i};
    }
    const double theta = std::atan2(target.dot(a), target.dot(j));
    const auto hits = [&](double delta, int* what) {
      const Vec2 dir = std::cos(delta) * j + std::sin(delta) * a;
      const Vec2 s0 = q + 1e-9 * c.w * dir, s1 = q + reach * dir;
      for (size_t k = 0; k < n; ++k) {
        if (std::find(incident.begin(), incident.end(), k) != incident.end()) continue;
        if (SegmentsIntersect(s0, s1, v[k], v[(k + 1) % n])) {
          if (what) *what = static_cast<int>(k);
          return true;
        }
      }
      return false;
    };
    constexpr int kSteps = 600;
    double hit_angle = theta;
    for (int k = 1; k <= kSteps; ++k) {
      const double delta = theta * k / kSteps;
      if (hits(delta, nullptr)) {
        double lo = theta * (k - 1) / kSteps, hi = delta;
        for (int it = 0; it < 40; ++it) {
          const double mid = 0.5 * (lo + hi);
          (hits(mid, nullptr) ? hi : lo) = mid;
        }
        hit_angle = hi;
        break;
      }
    }
    SCOPED_TRACE("trial " + std::to_string(trial) + " " + ToString(f));
    ++checked;
    // Features within a step of the target angle are ties; skip the verdict check there.
    if (std::abs(hit_angle - theta) < 1e-6) {
      EXPECT_NEAR(r.push.pivot_angle, theta, 1e-6);
      continue;
    }
    EXPECT_NEAR(r.push.pivot_angle, hit_angle, 1e-6);
    if (r.push.second_vertex >= 0) {
      ++second_vertex;
      // The stepped jaw touches the second vertex at the reported angle.
      const Vec2 x = v[static_cast<size_t>(r.push.second_vertex)] - q;
      EXPECT_NEAR(std::atan2(x.dot(a), x.dot(j)), hit_angle, 1e-6);
    } else {
      EXPECT_GE(r.push.far_end_edge, 0) << "flush reported but the jaw meets a feature";
      ++far_end;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(second_vertex + far_end, 5);
  RecordProperty("pivot_cases", std::to_string(checked) + " sv=" +
                                    std::to_string(second_vertex) +
                                    " far=" + std::to_string(far_end));
}


// ---- Rules 2c and 2d (issue 7): the rules that differ by model (push.h M1', M7). ----

PushRun EvaluateModel(const PerturbedPart& part, const Grasp& g, double w, double mu,
                      MechanicsModel model) {
  PushRun r;
  r.contact = FindFirstContact(part.v_P, g, w);
  r.push = Push(part, g, r.contact, Gripper{w, mu, model});
  return r;
}

// 2c, tilted sticking. Rectangle, C = (5,2), corner at q = (4,0), jaw tilted 40 deg from e0
// (theta = angle between the push direction and e0's normal = 40 deg), w = 4, mu = 0.7.
// D = 1 <= mu r = 1.4: C is in the cone. tan 40 = 0.839 >= 0.7.
//  - paper: sticks; push line (C - q).j = cos 40 - 2 sin 40 = -0.52 < 0: rotates-away.
//  - default: tilted beyond atan(mu): may slide, so M5: sigma_hi = max(0, 1 - 1.4) = 0, entry
//    offset min(1, 1.4) = 1, 1 cos 40 = 0.77 > 2 sin 40 = 1.29 fails: slip-not-guaranteed.
// Both fail: the verdicts agree, the reasons differ (the theorem of docs/model.md "Rule 2c").
TEST(PushRule2c, TiltedStickingCornerRunsSlipAnalysisInDefaultModel) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const Grasp g = CornerGrasp({4, 0}, Dir(-40 * kDeg));
  const PushRun paper = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kPaper);
  const PushRun def = EvaluateModel(part, g, 4.0, 0.7, MechanicsModel::kDefault);
  ASSERT_EQ(paper.contact.kind, FirstContact::Kind::kCornerOnEdge);
  EXPECT_EQ(paper.push.failure, PushFailure::kRotatesAway) << ToString(paper.push.failure);
  EXPECT_FALSE(paper.push.tilt_slips);
  EXPECT_EQ(def.push.failure, PushFailure::kSlipNotGuaranteed) << ToString(def.push.failure);
  EXPECT_TRUE(def.push.tilt_slips);
  EXPECT_TRUE(def.push.slip);
  // The same jaw at 30 deg (tan 0.577 < 0.7) is not tilted beyond the cone: both models stick
  // and both fail the push line ((1,2).j = 0.866 - 1 < 0) with rotates-away.
  const Grasp g30 = CornerGrasp({4, 0}, Dir(-30 * kDeg));
  for (const MechanicsModel m : {MechanicsModel::kPaper, MechanicsModel::kDefault}) {
    const PushRun r = EvaluateModel(part, g30, 4.0, 0.7, m);
    EXPECT_EQ(r.push.failure, PushFailure::kRotatesAway) << ToString(r.push.failure);
    EXPECT_FALSE(r.push.tilt_slips);
  }
  // Foot of C behind the jaw body (q = (6,0): D = -1, |D| <= 1.4) at 40 deg: the paper sticks
  // and rotates away; the default slides, away from C.
  const Grasp gb = CornerGrasp({6, 0}, Dir(-40 * kDeg));
  EXPECT_EQ(EvaluateModel(part, gb, 4.0, 0.7, MechanicsModel::kPaper).push.failure,
            PushFailure::kRotatesAway);
  EXPECT_EQ(EvaluateModel(part, gb, 4.0, 0.7, MechanicsModel::kDefault).push.failure,
            PushFailure::kSlipsAwayFromCom);
}

// 2c at a steep but admissible tilt: C = (5,2), q = (3.2,0), tilt 40 deg, mu = 1, w = 4.
// D = 1.8 <= 2 in the cone, tan 40 = 0.839 < 1: sticks in both models; push line
// 1.8 cos 40 - 2 sin 40 = 0.093 > 0; the pivot (reach 4: (10,0) is 6.8 away) lays e0 flush,
// jaw on [3.2, 7.2], foot 5 inside: success in the paper, zero-slip. C lies near the push line,
// and the default's sticking slide (1.5 x 2 x 40 deg = 2.094 > D) may carry the corner past the
// foot: com_not_covered, still not a tilt slip. With mu = 1.2 and q = (2.8,0) (D = 2.2 <= 2.4,
// push line 2.2 cos 40 - 2 sin 40 = 0.40 > 0, slide 2.094 < D) both models stick and succeed,
// the default over [2.8, 4.894].
TEST(PushRule2c, SteepTiltBelowFrictionAngleSticksInBothModels) {
  const PerturbedPart part = MakePart(kRect, kRectC);
  const Grasp g = CornerGrasp({3.2, 0}, Dir(-40 * kDeg));
  const PushRun p = EvaluateModel(part, g, 4.0, 1.0, MechanicsModel::kPaper);
  ASSERT_TRUE(p.push.ok) << ToString(p.push.failure);
  EXPECT_FALSE(p.push.slip);
  EXPECT_NEAR(p.push.jaw.t_lo, 3.2, kTol);
  EXPECT_NEAR(p.push.pivot_angle, 40 * kDeg, 1e-12);
  const PushRun d = EvaluateModel(part, g, 4.0, 1.0, MechanicsModel::kDefault);
  EXPECT_EQ(d.push.failure, PushFailure::kComNotCovered) << ToString(d.push.failure);
  EXPECT_FALSE(d.push.tilt_slips);
  const Grasp g2 = CornerGrasp({2.8, 0}, Dir(-40 * kDeg));
  for (const MechanicsModel m : {MechanicsModel::kPaper, MechanicsModel::kDefault}) {
    const PushRun r = EvaluateModel(part, g2, 4.0, 1.2, m);
    ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
    EXPECT_FALSE(r.push.slip);
    EXPECT_FALSE(r.push.tilt_slips);
    EXPECT_NEAR(r.push.jaw.t_lo, 2.8, kTol);
    EXPECT_NEAR(r.push.jaw.t_hi, m == MechanicsModel::kPaper ? 2.8 : 2.8 + 1.5 * 2 * 40 * kDeg,
                kTol);
    EXPECT_NEAR(r.push.pivot_angle, 40 * kDeg, 1e-12);
  }
}

// 2d, two-support ends. SecondVertexContactOnNonConvexPart's push (kDip, C = (2.5,2), q = (1,0),
// tilt 10 deg, mu = 1) ends on q and v2 = (4,-0.3): the final jaw line (3,-0.3) is
// atan(0.1) = 5.71 deg from e0, tan = 0.1 < 1, so the corner's share of the push lies in e0's
// cone: success in both models. FarEndContact's push (q = (1,0), w = 3, mu = 0.7) ends on q and
// p2 = (3.961,-0.481) on e1: 9.22 deg left between jaw and e0, tan = 0.162 < 0.7: success.
// With mu = 0.2 and C = (1.38,2): tan 10 = 0.176 < D / r = 0.19 <= 0.2 sticks, and at the end
// 0.162 < 0.2 still holds at q; the far corner on e1 (tan 0.312 > 0.2) fails as before.
TEST(PushRule2d, CornerAtTwoSupportEndIsWithinItsCone) {
  const PerturbedPart dip = MakePart(kDip, {2.5, 2});
  for (const MechanicsModel m : {MechanicsModel::kPaper, MechanicsModel::kDefault}) {
    const PushRun r = EvaluateModel(dip, CornerGrasp({1, 0}, Dir(-10 * kDeg)), 4.0, 1.0, m);
    ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
    EXPECT_EQ(r.push.second_vertex, 2);
    EXPECT_NEAR(r.push.end_tilt, std::atan(0.1), 1e-12);
    EXPECT_NEAR(r.push.end_tilt + r.push.pivot_angle, 10 * kDeg, 1e-12);
  }
  const std::vector<Vec2> v = {{0, 0}, {3, 0}, {5, -1}, {6, -1}, {6, 4}, {0, 4}};
  const double t = (-8 + std::sqrt(164.0)) / 10;
  const Vec2 p2 = Vec2(3, 0) + t * Vec2(2, -1);
  const double tilt = std::atan2(-p2.y(), p2.x() - 1);
  EXPECT_NEAR(tilt, 9.22 * kDeg, 0.01 * kDeg);
  for (const MechanicsModel m : {MechanicsModel::kPaper, MechanicsModel::kDefault}) {
    const PushRun r =
        EvaluateModel(MakePart(v, {2, 2}), CornerGrasp({1, 0}, Dir(-10 * kDeg)), 3.0, 0.7, m);
    ASSERT_TRUE(r.push.ok) << ToString(r.push.failure);
    EXPECT_EQ(r.push.far_end_edge, 1);
    EXPECT_NEAR(r.push.end_tilt, tilt, 1e-12);
    const PushRun s =
        EvaluateModel(MakePart(v, {1.38, 2}), CornerGrasp({1, 0}, Dir(-10 * kDeg)), 3.0, 0.2, m);
    EXPECT_EQ(s.push.failure, PushFailure::kFarEndContact) << ToString(s.push.failure);
    EXPECT_NEAR(s.push.end_tilt, tilt, 1e-12);
    EXPECT_LT(std::tan(s.push.end_tilt), 0.2);
  }
}

// The theorem behind 2c and 2d on random parts and grasps (push_test's RandomCase, 20,000):
//  - both models give the same verdict and the same aligned jaw on every case without a slip;
//    with a slip the default's range is the paper's extended by the slide overshoot (same
//    start, a later end), and the default succeeds only where the paper does;
//  - where they differ (tilt_slips: C in the cone, tan(theta) >= mu) the paper's reason is
//    rotates-away and the default's slip-not-guaranteed or slips-away-from-com;
//  - every corner pivot that ends on two supports has end_tilt < the start tilt and
//    tan(end_tilt) < mu, so first-contact-slides never fires.
// If M2 (the push-line vote) changed, these would fail and the rules would start to matter.
TEST(PushRule2c, ModelsAgreeOnEveryVerdictOnRandomCases) {
  std::mt19937_64 rng(27182);
  int tilt_slips = 0, two_support_corner = 0, ok = 0, slips = 0, slips_ok = 0;
  int tilt_slips_m5 = 0, slips_only_paper = 0, stick_slides = 0, stick_slide_obstructed = 0;
  int stick_slide_uncovered = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Case c = RandomCase(rng);
    const PushRun p = EvaluateModel(c.part, c.grasp, c.w, c.mu, MechanicsModel::kPaper);
    const PushRun d = EvaluateModel(c.part, c.grasp, c.w, c.mu, MechanicsModel::kDefault);
    SCOPED_TRACE("trial " + std::to_string(trial));
    if (p.push.slip || d.push.slip) {
      ++slips;
      // The default fails or agrees: never ok where the paper fails.
      EXPECT_TRUE(!d.push.ok || p.push.ok) << ToString(p.push.failure);
      if (d.push.tilt_slips) {
        // A tilt slip (C in the cone, tan(theta) >= mu, C ahead of the corner) enters M5,
        // whose rotation check cannot pass (offset <= mu r <= r tan(theta)); the paper sticks
        // and its push line fails the same inequality.
        ++tilt_slips_m5;
        EXPECT_FALSE(p.push.slip);
        EXPECT_FALSE(p.push.tilt_slips);
        EXPECT_EQ(p.push.failure, PushFailure::kRotatesAway) << ToString(p.push.failure);
        EXPECT_EQ(d.push.failure, PushFailure::kSlipNotGuaranteed) << ToString(d.push.failure);
      } else if (!d.push.ok && p.push.ok) {
        // Only the longer slide (or its rotation check where it may stop) fails the default.
        ++slips_only_paper;
        EXPECT_TRUE(d.push.slip);
        EXPECT_TRUE(d.push.failure == PushFailure::kSlipNotGuaranteed ||
                    d.push.failure == PushFailure::kSlipObstructed ||
                    d.push.failure == PushFailure::kSlipLeavesEdge ||
                    d.push.failure == PushFailure::kSlipRangeFails)
            << ToString(d.push.failure);
      } else if (!d.push.ok) {
        // Both fail; both slid, on the same edge (the paper's reason may come earlier in M5).
        EXPECT_TRUE(p.push.slip);
        EXPECT_EQ(p.push.aligned_edge, d.push.aligned_edge);
      }
      if (d.push.ok) {
        ++slips_ok;
        EXPECT_EQ(p.push.jaw.o_P, d.push.jaw.o_P);
        EXPECT_EQ(p.push.jaw.u_P, d.push.jaw.u_P);
        EXPECT_LE(d.push.jaw.t_lo, p.push.jaw.t_lo + 1e-12);
        EXPECT_GE(d.push.jaw.t_hi, p.push.jaw.t_hi - 1e-12);
        EXPECT_GT(d.push.jaw.t_hi - d.push.jaw.t_lo, p.push.jaw.t_hi - p.push.jaw.t_lo - 1e-12);
      }
      continue;
    }
    // A sticking corner that ends flush gets the default's sticking slide: a range containing
    // the paper's placement, which can only add an obstruction or a coverage failure (the slid
    // corner reaching the foot of C: M2 gives only r tan theta < D, and the slide is 1.5 r theta).
    // (The obstruction is checked before coverage, so it can also replace the paper's
    // com_not_covered.)
    const bool stick_slide =
        d.contact.kind == FirstContact::Kind::kCornerOnEdge && p.push.jaw.edge >= 0 &&
        p.push.pivot_angle > 0 &&
        (p.push.ok || p.push.failure == PushFailure::kComNotCovered);
    if (stick_slide && d.push.failure != p.push.failure) {
      if (d.push.failure == PushFailure::kSlipObstructed) {
        ++stick_slide_obstructed;
      } else {
        ++stick_slide_uncovered;
        EXPECT_EQ(d.push.failure, PushFailure::kComNotCovered) << ToString(d.push.failure);
        // Only where the slid corner may reach the foot of C: the paper's jaw covers [t, t + w]
        // with q at one end, C's foot D from it.
        ASSERT_TRUE(p.push.ok);
        const double t = p.push.jaw.t_lo, foot = p.push.foot_s;
        EXPECT_GE(kStickSlide * d.push.r * d.push.pivot_angle,
                  std::min(foot - t, t + c.w - foot) - 2e-9 * c.w);
      }
      continue;
    }
    ASSERT_EQ(p.push.ok, d.push.ok) << ToString(p.push.failure) << " vs "
                                    << ToString(d.push.failure);
    EXPECT_FALSE(p.push.tilt_slips);
    EXPECT_NE(d.push.failure, PushFailure::kFirstContactSlides);
    if (d.push.tilt_slips) {
      ++tilt_slips;
      EXPECT_EQ(p.push.failure, PushFailure::kRotatesAway);
      EXPECT_TRUE(d.push.failure == PushFailure::kSlipNotGuaranteed ||
                  d.push.failure == PushFailure::kSlipsAwayFromCom)
          << ToString(d.push.failure);
    } else {
      EXPECT_EQ(p.push.failure, d.push.failure);
    }
    if (p.push.ok) {
      ++ok;
      EXPECT_EQ(p.push.jaw.o_P, d.push.jaw.o_P);
      EXPECT_EQ(p.push.jaw.u_P, d.push.jaw.u_P);
      if (stick_slide) {
        ++stick_slides;
        EXPECT_LE(d.push.jaw.t_lo, p.push.jaw.t_lo + 1e-12);
        EXPECT_GE(d.push.jaw.t_hi, p.push.jaw.t_hi - 1e-12);
        EXPECT_NEAR(d.push.jaw.t_hi - d.push.jaw.t_lo, kStickSlide * d.push.r * d.push.pivot_angle,
                    1e-9 * c.w);
        // Where it succeeds the slid corner stays short of the foot of C (M4).
        EXPECT_TRUE(d.push.foot_s > d.push.jaw.t_hi && d.push.foot_s < d.push.jaw.t_lo + c.w);
      } else {
        EXPECT_EQ(p.push.jaw.t_lo, d.push.jaw.t_lo);
        EXPECT_EQ(p.push.jaw.t_hi, d.push.jaw.t_hi);
      }
    }
    if (d.contact.kind == FirstContact::Kind::kCornerOnEdge && !d.push.slip &&
        (d.push.second_vertex >= 0 || d.push.far_end_edge >= 0)) {
      ++two_support_corner;
      EXPECT_GT(d.push.end_tilt, 0.0);
      EXPECT_LT(std::tan(d.push.end_tilt), c.mu);
    }
  }
  EXPECT_GT(tilt_slips, 50);
  EXPECT_GT(two_support_corner, 20);
  EXPECT_GT(ok, 500);
  EXPECT_GT(slips_ok, 20);
  EXPECT_GT(tilt_slips_m5, 50);
  EXPECT_GT(slips_only_paper, 5);
  EXPECT_GT(stick_slides, 100);
  EXPECT_GT(stick_slide_uncovered, 0);
  std::printf("stick_slides %d stick_slide_obstructed %d stick_slide_uncovered %d\n", stick_slides,
              stick_slide_obstructed, stick_slide_uncovered);
  std::printf("slips %d slips_ok %d tilt_slips %d tilt_slips_m5 %d slips_only_paper %d\n", slips,
              slips_ok, tilt_slips, tilt_slips_m5, slips_only_paper);
  RecordProperty("slips", slips);
  RecordProperty("tilt_slips_m5", tilt_slips_m5);
  RecordProperty("tilt_slips", tilt_slips);
  RecordProperty("two_support_corner", two_support_corner);
}

}  // namespace
}  // namespace tolgrasp

namespace tolgrasp {
namespace {

// The pivot sweep and the slip obstruction test through boundary boxes (only the chunks that
// can matter) must give the same PushOutcome, field for field and bit for bit, as the full
// walks: random
// 30-1,000-vertex star outlines, perturbed, random grasps sharing approach directions, each
// under both models, and a range of friction and widths. Not vacuous: many pivots end on a second vertex,
// some on the jaw's far end, and slip pushes are both obstructed and not.
TEST(PushTest, SearchesWithBoundaryBoxesMatchWalks) {
  std::mt19937_64 rng(0x9175e);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  int pushes = 0, mismatches = 0, second_vertex = 0, far_end = 0, ok = 0, obstructed = 0;
  int slip_clear = 0;
  BoundaryBoxes boxes;
  const int sizes[] = {30, 100, 300, 1000};
  // 96 outlines, both models on each grasp: under issue 7's default model (the overshooting
  // slide's rotation check) few slip pushes reach the obstruction test, so it needs many.
  for (int trial = 0; trial < 96; ++trial) {
    const int n = sizes[trial % 4];
    PerturbedPart part;
    for (int i = 0; i < n; ++i) {
      const double t = 2 * std::numbers::pi * (i + 0.5 * unit(rng)) / n;
      const double r = 40 * (1 + 0.2 * std::cos(3 * t + trial) + 0.1 * std::cos(7 * t) +
                             (n <= 100 ? 0.2 : 0.02) * (unit(rng) - 0.5));
      part.v_P.emplace_back(r * std::cos(t), r * std::sin(t));
    }
    part.p_PC = Vec2(4 * (unit(rng) - 0.5), 4 * (unit(rng) - 0.5));
    const double width = 20 + 40 * unit(rng), mu = 0.2 + unit(rng);
    boxes.Build(part.v_P);
    for (int dir = 0; dir < 8; ++dir) {
      const double ang = 2 * std::numbers::pi * unit(rng);
      const Vec2 a(std::cos(ang), std::sin(ang));
      for (int q = 0; q < 80; ++q) {
        Grasp g;
        g.a_P = a;
        g.side = unit(rng) < 0.5 ? 1 : -1;
        g.p_P = (unit(rng) - 0.5) * 80 * LeftPerp(a) - 60 * a;
        const FirstContact contact = FindFirstContact(part.v_P, g, width);
        if (contact.kind == FirstContact::Kind::kNone) continue;
        // Both models on every grasp (the default's stricter M5 stops most of its slips
        // before the obstruction test).
        for (const MechanicsModel model : {MechanicsModel::kDefault, MechanicsModel::kPaper}) {
          const Gripper gripper{width, mu, model};
          const PushOutcome walk = Push(part, g, contact, gripper);
          const PushOutcome fast = Push(part, g, contact, gripper, &boxes);
          ++pushes;
          ok += walk.ok ? 1 : 0;
          second_vertex += walk.second_vertex >= 0 ? 1 : 0;
          far_end += walk.far_end_edge >= 0 ? 1 : 0;
          obstructed += walk.failure == PushFailure::kSlipObstructed ? 1 : 0;
          slip_clear += walk.slip && walk.failure != PushFailure::kSlipObstructed ? 1 : 0;
          const bool same =
              fast.ok == walk.ok && fast.failure == walk.failure && fast.slip == walk.slip &&
              fast.second_vertex == walk.second_vertex &&
              fast.far_end_edge == walk.far_end_edge && fast.aligned_edge == walk.aligned_edge &&
              bits(fast.pivot_angle) == bits(walk.pivot_angle) &&
              bits(fast.end_tilt) == bits(walk.end_tilt) && bits(fast.r) == bits(walk.r) &&
              bits(fast.foot_s) == bits(walk.foot_s) && fast.jaw.edge == walk.jaw.edge &&
              bits(fast.jaw.o_P.x()) == bits(walk.jaw.o_P.x()) &&
              bits(fast.jaw.o_P.y()) == bits(walk.jaw.o_P.y()) &&
              bits(fast.jaw.u_P.x()) == bits(walk.jaw.u_P.x()) &&
              bits(fast.jaw.t_lo) == bits(walk.jaw.t_lo) &&
              bits(fast.jaw.t_hi) == bits(walk.jaw.t_hi) &&
              bits(fast.jaw.contact_lo) == bits(walk.jaw.contact_lo) &&
              bits(fast.jaw.contact_hi) == bits(walk.jaw.contact_hi);
          if (!same && ++mismatches <= 10) {
            ADD_FAILURE() << "n " << n << " trial " << trial << ": walk "
                          << ToString(walk.failure) << " v" << walk.second_vertex << " f" << walk.far_end_edge << ", fast "
                          << ToString(fast.failure) << " v" << fast.second_vertex << " f"
                          << fast.far_end_edge;
          }
        }
      }
    }
  }
  std::printf("pushes %d ok %d second-vertex %d far-end %d slip-obstructed %d slip-clear %d\n",
              pushes, ok, second_vertex, far_end, obstructed, slip_clear);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(pushes, 30000);
  EXPECT_GT(second_vertex, 600);
  EXPECT_GT(far_end, 40);
  EXPECT_GT(ok, 600);
  EXPECT_GT(obstructed, 50);
  EXPECT_GT(slip_clear, 100);
}

}  // namespace
}  // namespace tolgrasp
