// Calibration of the MuJoCo push-grasp simulation (sim/push_grasp_sim.h) on hand-checkable
// cases, before it is used to judge the model (docs/model.md "Validation in a physics
// engine"). Each case states the mechanics it checks and has a contrasting case that must come
// out the other way, so a simulation that always said "held" or never moved would fail.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/grasp_evaluator.h"
#include "sim/convex_pieces.h"
#include "sim/push_grasp_sim.h"

namespace tolgrasp::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

PerturbedPart Rectangle() {  // 40 x 20, C at the centre
  PerturbedPart part;
  part.v_P = {{0, 0}, {40, 0}, {40, 20}, {0, 20}};
  part.p_PC = {20, 10};
  return part;
}

// Approach from below (-y), turned clockwise by phi from the edge's inward normal +y.
Grasp FromBelow(double x, double phi_deg, int side) {
  Grasp g;
  g.p_P = {x, 0};
  g.a_P = {std::sin(phi_deg * kDeg), std::cos(phi_deg * kDeg)};
  g.phi = phi_deg * kDeg;
  g.side = side;
  return g;
}

double Area(const std::vector<Vec2>& v) {
  double a = 0;
  for (std::size_t i = 0; i < v.size(); ++i) a += Cross(v[i], v[(i + 1) % v.size()]);
  return a / 2;
}

TEST(ConvexPieces, TileNonConvexOutlinesWithConvexPieces) {
  // An L (one reflex vertex) and a U (two): pieces convex, CCW, areas sum to the outline's.
  const std::vector<std::vector<Vec2>> outlines = {
      {{0, 0}, {30, 0}, {30, 8}, {8, 8}, {8, 25}, {0, 25}},
      {{0, 0}, {30, 0}, {30, 20}, {22, 20}, {22, 6}, {8, 6}, {8, 20}, {0, 20}}};
  for (const auto& outline : outlines) {
    const auto pieces = ConvexPieces(outline);
    EXPECT_GE(pieces.size(), 2u);
    EXPECT_LE(pieces.size(), outline.size() - 2);
    double sum = 0;
    for (const auto& piece : pieces) {
      EXPECT_TRUE(IsConvexCcw(piece));
      EXPECT_GT(Area(piece), 0);
      sum += Area(piece);
    }
    EXPECT_NEAR(sum, Area(outline), 1e-9);
  }
  EXPECT_EQ(ConvexPieces(Rectangle().v_P).size(), 1u);
}

// 1. A rectangle pushed square-on (jaw flush on the long edge, C over the jaw) does not turn,
// the contact sticks, and the grasp closes. Contrast: the same push with C's foot outside the
// jaw turns the part and the grasp is lost.
TEST(PushGraspSim, RectanglePushedSquareOnSticksAndCloses) {
  const Gripper gripper{10, 0.5, MechanicsModel::kDefault};
  const PerturbedPart part = Rectangle();
  const Grasp covered = FromBelow(25, 0, +1);  // jaw over x in [15, 25]; C at x = 20
  ASSERT_TRUE(GraspSucceedsReference(part, covered, gripper));
  const SimOutcome held = SimulatePushGrasp(part, covered, gripper);
  EXPECT_TRUE(held.success) << held.reason;
  EXPECT_LT(std::abs(held.push_rotation), 0.2 * kDeg);
  EXPECT_LT(std::abs(held.corner_at_end_P.x() - held.corner_at_contact_P.x()), 0.02 * 10);

  const Grasp off = FromBelow(15, 0, +1);  // jaw over [5, 15]: C's foot outside
  ASSERT_FALSE(GraspSucceedsReference(part, off, gripper));
  const SimOutcome lost = SimulatePushGrasp(part, off, gripper);
  EXPECT_FALSE(lost.success) << lost.reason;
  EXPECT_GT(std::abs(lost.push_rotation), 10 * kDeg);
}

// 2. A jaw corner on the long edge with C outside the friction cone (|D| = 10 > mu r = 3):
// the contact slides towards the foot of C and the part turns the way M2 predicts. With the jaw
// body towards the foot, the edge turns onto the jaw (+10 degrees, CCW) and the corner slides
// from x = 30 towards the foot, stopping no later than the sticking band's edge x = 23
// (push.h M5). With the jaw body away from the foot (corner at x = 10), the edge lifts off the
// jaw: the part turns the other way (CW).
TEST(PushGraspSim, ComOutsideFrictionConeTurnsThePredictedWay) {
  const Gripper gripper{10, 0.3, MechanicsModel::kDefault};
  const PerturbedPart part = Rectangle();
  const Grasp towards = FromBelow(30, -10, +1);  // jaw runs from x = 30 to the left, down
  const SimOutcome aligned = SimulatePushGrasp(part, towards, gripper);
  EXPECT_NEAR(aligned.push_rotation, 10 * kDeg, 1.5 * kDeg) << aligned.reason;
  EXPECT_LT(aligned.corner_at_end_P.x(), aligned.corner_at_contact_P.x() - 1);  // slid
  EXPECT_GT(aligned.corner_at_end_P.x(), 23 - 1.0);  // not past the band's edge
  EXPECT_TRUE(aligned.success) << aligned.reason;

  const Grasp away = FromBelow(10, -10, +1);  // jaw runs from x = 10 to the left
  const SimOutcome lifted = SimulatePushGrasp(part, away, gripper);
  EXPECT_LT(lifted.push_rotation, -2 * kDeg) << lifted.reason;

  // The same corner with C inside the cone (mu = 1.2: |D| = 10 <= 12) slides less: the model's
  // M1 calls it sticking; the simulation still slides it about 1 unit (docs/model.md, 2c).
  const Gripper sticky{10, 1.2, MechanicsModel::kDefault};
  const SimOutcome pivot = SimulatePushGrasp(part, towards, sticky);
  EXPECT_NEAR(pivot.push_rotation, 10 * kDeg, 1.5 * kDeg) << pivot.reason;
  EXPECT_LT((pivot.corner_at_end_P - pivot.corner_at_contact_P).norm(),
            0.8 * (aligned.corner_at_end_P - aligned.corner_at_contact_P).norm());
}

// 3. Jaw 2 closing on a steep edge slides down it; on the same edge with friction above its
// slope it sticks and closes. Part: a stepped plate, top y = 20 for x <= 25, a 45-degree
// chamfer down to (30, 15), then y = 15 to x = 40. Jaw 1 flush on the bottom over x in
// [26, 36] with C above it; the highest point of the band is jaw 2's left corner on the
// chamfer at x = 26.
// mu = 0.3 (atan 16.7 deg < 45): the corner slides. The paper's rule 3 has the part translate
// along the jaws until the corner reaches (30, 15); the simulation (like MECHANICS.md's force
// balance, rule 2b: alpha = 45 > 2 atan(0.3) = 33.4 degrees) has it tip about jaw 1's contact
// end instead: it turns by several degrees while jaw 2 closes and is not held.
// mu = 1.2 (atan 50 deg > 45): the corner sticks where it touched and closes by friction.
TEST(PushGraspSim, SteepEdgeSlidesUnderJawTwo) {
  PerturbedPart part;
  part.v_P = {{0, 0}, {40, 0}, {40, 15}, {30, 15}, {25, 20}, {0, 20}};
  part.p_PC = {31, 7};
  const Grasp grasp = FromBelow(36, 0, +1);
  auto close_turn = [](const SimOutcome& o) {
    double lo = 0, hi = 0;
    for (const SimSample& s : o.trajectory) {
      if (s.phase != 2) continue;
      lo = std::min(lo, s.theta);
      hi = std::max(hi, s.theta);
    }
    return hi - lo;
  };
  const SimOutcome slid = SimulatePushGrasp(part, grasp, {10, 0.3, MechanicsModel::kDefault});
  EXPECT_LT(std::abs(slid.push_rotation), 0.5 * kDeg) << slid.reason;
  EXPECT_GT(close_turn(slid), 3 * kDeg) << slid.reason;
  EXPECT_FALSE(slid.success) << slid.reason;
  const SimOutcome stuck = SimulatePushGrasp(part, grasp, {10, 1.2, MechanicsModel::kDefault});
  EXPECT_LT(std::abs(stuck.close_shift), 0.3) << stuck.reason;
  EXPECT_LT(close_turn(stuck), 1 * kDeg) << stuck.reason;
  EXPECT_TRUE(stuck.success) << stuck.reason;
}

// 4. Rule 2b's key points from the slip sweep (bench/slip_sweep.cc, docs/model.md "Rule 2b").
// A stepped plate, top y = 20 for x <= x0, a chamfer of angle alpha down to y = 15, flat to
// x = 40; jaw 1 flush on the bottom over [26, 36], C = (31, 7); jaw 2's left corner at x = 26
// halfway down the chamfer. mu = 0.7 (atan 35 deg): the corner is steep for alpha > 35.
//  - alpha = 40 (5 deg beyond the cone, inside the old limit 2 atan(0.7) = 70 deg): the part
//    tips about 1 degree while jaw 2 closes and stalls at a zero-margin pose: not held. The old
//    default and the paper credited slip closure; the default now fails it (slip_tips).
//  - alpha = 55: the part tips about 4 degrees until the lower shelf meets jaw 2: held. The
//    paper's "the part rotates into slip closure" is right here; the default is pessimistic.
// So no angle limit separates the two outcomes (and at 45 degrees the validation's gusset and
// inner chamfer were not held): the default credits no slip closure. Cost: 2 simulations.
PerturbedPart ChamferPlate(double alpha_deg) {
  const double run = 5 / std::tan(alpha_deg * kDeg);
  const double x0 = 26 - 0.5 * run;
  PerturbedPart part;
  part.v_P = {{0, 0}, {40, 0}, {40, 15}, {x0 + run, 15}, {x0, 20}, {0, 20}};
  part.p_PC = {31, 7};
  return part;
}

TEST(PushGraspSim, SlipClosureHeldOrNotWhateverTheAngleLimit) {
  const Grasp grasp = FromBelow(36, 0, +1);
  const Gripper def{10, 0.7, MechanicsModel::kDefault};
  const Gripper paper{10, 0.7, MechanicsModel::kPaper};
  const PerturbedPart near_cone = ChamferPlate(40);
  EXPECT_FALSE(GraspSucceedsReference(near_cone, grasp, def));
  EXPECT_TRUE(GraspSucceedsReference(near_cone, grasp, paper));
  const SimOutcome stalled = SimulatePushGrasp(near_cone, grasp, def);
  EXPECT_FALSE(stalled.success) << stalled.reason;
  const PerturbedPart steep = ChamferPlate(55);
  EXPECT_FALSE(GraspSucceedsReference(steep, grasp, def));
  EXPECT_TRUE(GraspSucceedsReference(steep, grasp, paper));
  const SimOutcome tipped = SimulatePushGrasp(steep, grasp, def);
  EXPECT_TRUE(tipped.success) << tipped.reason;
}

// Quasi-static: halving the push speed changes no verdict and no final angle by more than
// 0.3 degrees, on the cases above.
TEST(PushGraspSim, HalvingThePushSpeedChangesNothing) {
  const PerturbedPart part = Rectangle();
  SimOptions slow;
  slow.push_speed /= 2;
  const Gripper gripper{10, 0.3, MechanicsModel::kDefault};
  for (const Grasp& grasp : {FromBelow(30, -10, +1), FromBelow(25, 0, +1), FromBelow(15, 0, +1)}) {
    const SimOutcome a = SimulatePushGrasp(part, grasp, gripper);
    const SimOutcome b = SimulatePushGrasp(part, grasp, gripper, slow);
    EXPECT_EQ(a.success, b.success) << a.reason << " vs " << b.reason;
    if (a.success) {
      EXPECT_NEAR(a.push_rotation, b.push_rotation, 0.3 * kDeg);
    }
  }
}

// The two hold tests each start from the squeezed state (restored with mj_copyData): the
// standard test's displacement is bit for bit the same whatever the small test before it did
// (0.2, 0.9 or 0 x the wrenches), on a held grasp and on a sliding one. Contrast: the small
// test's own displacement does change with its size (0.9 against 0.2).
TEST(PushGraspSim, HoldTestsStartFromTheSameSqueezedState) {
  const PerturbedPart part = Rectangle();
  const Gripper gripper{10, 0.3, MechanicsModel::kDefault};
  int compared = 0;
  for (const Grasp& grasp : {FromBelow(25, 0, +1), FromBelow(30, -10, +1)}) {
    SimOptions big, none;
    big.small_test_scale = 0.9;
    none.small_test_scale = 0;
    const SimOutcome a = SimulatePushGrasp(part, grasp, gripper);
    const SimOutcome b = SimulatePushGrasp(part, grasp, gripper, big);
    const SimOutcome c = SimulatePushGrasp(part, grasp, gripper, none);
    ASSERT_EQ(a.reason, b.reason);
    ASSERT_EQ(a.reason, c.reason);
    if (a.reason == "squeezed_out" || a.reason == "jaw1_lost" || a.reason == "jaw2_lost") continue;
    EXPECT_EQ(a.test_displacement, b.test_displacement);
    EXPECT_EQ(a.test_displacement, c.test_displacement);
    EXPECT_GT(b.test_displacement_small, a.test_displacement_small);
    ++compared;
  }
  EXPECT_GE(compared, 1);
}

TEST(PushGraspSim, DeterministicAndMissesReportedAsNoContact) {
  const PerturbedPart part = Rectangle();
  const Gripper gripper{10, 0.3, MechanicsModel::kDefault};
  const SimOutcome a = SimulatePushGrasp(part, FromBelow(30, -10, +1), gripper);
  const SimOutcome b = SimulatePushGrasp(part, FromBelow(30, -10, +1), gripper);
  EXPECT_EQ(a.push_rotation, b.push_rotation);
  EXPECT_EQ(a.trajectory.size(), b.trajectory.size());
  const SimOutcome miss = SimulatePushGrasp(part, FromBelow(80, 0, -1), gripper);
  EXPECT_FALSE(miss.success);
  EXPECT_EQ(miss.reason, "no_contact");
}

}  // namespace
}  // namespace tolgrasp::sim
