// f_C: first contact of a swept jaw segment with a (possibly non-convex) polygon.
// Expected values are worked out by hand in each test's comment; jaw coordinates are
// lat = (x - p).d (position along the face, u) and along = (x - p).a (travel to reach x).
#include "core/first_contact.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace tolgrasp {
namespace {

constexpr double kEps = 1e-12;

Grasp MakeGrasp(Vec2 p, Vec2 a, int side) {
  Grasp g;
  g.p_P = p;
  g.a_P = a.normalized();
  g.side = side;
  return g;
}

const std::vector<Vec2> kSquare = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};

// Square [0,2]^2 approached from below, a = (0,1), p = (0.5,-3), side +1: d = LeftPerp(a) =
// (-1,0), the face covers x in [0.5 - w, 0.5] = [-0.5, 0.5] for w = 1. The bottom edge 0 is
// parallel to the face: flush, travel 3, overlap lat in [0, 0.5] (vertex (0,0) has lat 0.5).
TEST(FirstContactTest, FlushOnNominalEdge) {
  const FirstContact c = FindFirstContact(kSquare, MakeGrasp({0.5, -3}, {0, 1}, +1), 1.0);
  ASSERT_EQ(c.kind, FirstContact::Kind::kFlush) << ToString(c.kind);
  EXPECT_EQ(c.edge, 0);
  EXPECT_NEAR(c.travel, 3.0, kEps);
  EXPECT_NEAR(c.u_lo, 0.0, kEps);
  EXPECT_NEAR(c.u_hi, 0.5, kEps);
  EXPECT_NEAR(c.u, 0.25, kEps);
  EXPECT_NEAR(c.q_P.x(), 0.25, kEps);
  EXPECT_NEAR(c.q_P.y(), 0.0, kEps);
}

// Same square, approach tilted: a = (sin t, cos t), t = 10 deg, jaw corner p = (1, -3),
// side -1: d = -LeftPerp(a) = (cos t, -sin t) -- the face runs right and DOWN from the corner,
// so the corner u = 0 is its highest point on the bottom edge. Travel to the bottom edge at
// x = 1 + tau sin t: 0 = -3 + tau cos t -> tau = 3 / cos t, q = (1 + 3 tan t, 0).
TEST(FirstContactTest, CornerOnEdge) {
  const double t = 10 * std::numbers::pi / 180;
  const FirstContact c = FindFirstContact(
      kSquare, MakeGrasp({1, -3}, {std::sin(t), std::cos(t)}, -1), 0.8);
  ASSERT_EQ(c.kind, FirstContact::Kind::kCornerOnEdge) << ToString(c.kind);
  EXPECT_EQ(c.edge, 0);
  EXPECT_EQ(c.vertex, -1);
  EXPECT_NEAR(c.travel, 3 / std::cos(t), 1e-12);
  EXPECT_NEAR(c.u, 0.0, kEps);
  EXPECT_NEAR(c.q_P.x(), 1 + 3 * std::tan(t), 1e-12);
  EXPECT_NEAR(c.q_P.y(), 0.0, 1e-12);
}

// The other corner: side +1 makes d = (-cos t, sin t), the face runs left and UP from p, so its
// far corner u = w = 0.8 is the lowest point and meets the bottom edge first:
// corner at p + tau a + w d has y = -3 + tau cos t + 0.8 sin t = 0.
TEST(FirstContactTest, FarCornerOnEdge) {
  const double t = 10 * std::numbers::pi / 180;
  const FirstContact c = FindFirstContact(
      kSquare, MakeGrasp({1.9, -3}, {std::sin(t), std::cos(t)}, +1), 0.8);
  ASSERT_EQ(c.kind, FirstContact::Kind::kCornerOnEdge) << ToString(c.kind);
  EXPECT_EQ(c.edge, 0);
  EXPECT_NEAR(c.u, 0.8, kEps);
  EXPECT_NEAR(c.travel, (3 - 0.8 * std::sin(t)) / std::cos(t), 1e-12);
  EXPECT_NEAR(c.q_P.y(), 0.0, 1e-12);
}

// Triangle with its apex (0,0) pointing down: (0,0), (2,3), (-2,3) (CCW, area 6).
// a = (0,1), p = (-0.3,-5), side -1: d = (1,0), face x in [-0.3, 0.7]. The apex has
// lat 0.3, along 5 and is the lowest point: vertex-on-face, u = 0.3, travel 5.
TEST(FirstContactTest, VertexOnFace) {
  const std::vector<Vec2> tri = {{0, 0}, {2, 3}, {-2, 3}};
  const FirstContact c = FindFirstContact(tri, MakeGrasp({-0.3, -5}, {0, 1}, -1), 1.0);
  ASSERT_EQ(c.kind, FirstContact::Kind::kVertexOnFace) << ToString(c.kind);
  EXPECT_EQ(c.vertex, 0);
  EXPECT_EQ(c.edge, -1);
  EXPECT_NEAR(c.u, 0.3, kEps);
  EXPECT_NEAR(c.travel, 5.0, kEps);
  EXPECT_EQ(c.q_P, Vec2(0, 0));
}

// Contact behind the jaw's start: p = (-0.3, 1) lies above the apex, so the first contact
// (the same apex) has travel -1.
TEST(FirstContactTest, NegativeTravel) {
  const std::vector<Vec2> tri = {{0, 0}, {2, 3}, {-2, 3}};
  const FirstContact c = FindFirstContact(tri, MakeGrasp({-0.3, 1}, {0, 1}, -1), 1.0);
  ASSERT_EQ(c.kind, FirstContact::Kind::kVertexOnFace);
  EXPECT_NEAR(c.travel, -1.0, kEps);
}

// The face strip x in [10, 11] misses the triangle (|x| <= 2) entirely.
TEST(FirstContactTest, JawMisses) {
  const std::vector<Vec2> tri = {{0, 0}, {2, 3}, {-2, 3}};
  const FirstContact c = FindFirstContact(tri, MakeGrasp({10, -5}, {0, 1}, -1), 1.0);
  EXPECT_EQ(c.kind, FirstContact::Kind::kNone);
  EXPECT_EQ(c.edge, -1);
  EXPECT_EQ(c.vertex, -1);
}

// U-channel opening upwards, arm tops sloped:
//   v0 (0,0) v1 (6,0) v2 (6,4) v3 (5,3.5) v4 (5,1) v5 (1,1) v6 (1,3.5) v7 (0,4).
// Approach from above: a = (0,-1), p = (0.3, 10), side +1: d = LeftPerp(a) = (1,0), w = 5,
// face x in [0.3, 5.3]. along(x) = 10 - y. Candidates:
//   corner u=0 on the left arm top e6 (1,3.5)->(0,4) at x = 0.3: y = 3.85, along 6.15;
//   vertex v6 (1,3.5) along 6.5, v3 (5,3.5) along 6.5;
//   corner u=w on the right arm top e2 (6,4)->(5,3.5) at x = 5.3: y = 3.65, along 6.35;
//   the base edge e4 (5,1)->(1,1): along 9 (what a convex-hull shortcut would miss).
// First: corner u = 0 on e6 at (0.3, 3.85), travel 6.15.
TEST(FirstContactTest, UChannelArmTipHitBeforeBase) {
  const std::vector<Vec2> u_channel = {{0, 0}, {6, 0}, {6, 4}, {5, 3.5},
                                       {5, 1}, {1, 1}, {1, 3.5}, {0, 4}};
  const FirstContact c = FindFirstContact(u_channel, MakeGrasp({0.3, 10}, {0, -1}, +1), 5.0);
  ASSERT_EQ(c.kind, FirstContact::Kind::kCornerOnEdge) << ToString(c.kind);
  EXPECT_EQ(c.edge, 6);
  EXPECT_NEAR(c.u, 0.0, kEps);
  EXPECT_NEAR(c.travel, 6.15, 1e-12);
  EXPECT_NEAR(c.q_P.x(), 0.3, 1e-12);
  EXPECT_NEAR(c.q_P.y(), 3.85, 1e-12);

  // A narrow jaw inside the gap, x in [2, 4], reaches the base: flush on e4 over [2, 4].
  const FirstContact base = FindFirstContact(u_channel, MakeGrasp({2, 10}, {0, -1}, +1), 2.0);
  ASSERT_EQ(base.kind, FirstContact::Kind::kFlush) << ToString(base.kind);
  EXPECT_EQ(base.edge, 4);
  EXPECT_NEAR(base.travel, 9.0, kEps);
  EXPECT_NEAR(base.u_lo, 0.0, kEps);
  EXPECT_NEAR(base.u_hi, 2.0, kEps);

  // A jaw x in [2, 5.5] straddles the right arm: the arm's top vertex v3 (5, 3.5) has lat 3,
  // along 6.5; e2's crossing with x = 5.5 has y = 3.75, along 6.25 < 6.5, so the corner
  // u = w on e2 is first.
  const FirstContact arm = FindFirstContact(u_channel, MakeGrasp({2, 10}, {0, -1}, +1), 3.5);
  ASSERT_EQ(arm.kind, FirstContact::Kind::kCornerOnEdge);
  EXPECT_EQ(arm.edge, 2);
  EXPECT_NEAR(arm.u, 3.5, kEps);
  EXPECT_NEAR(arm.travel, 6.25, 1e-12);
}

// Brute-force reference: sample the swept face densely against the exact segment-vs-polygon
// travel; FindFirstContact must never report a later travel than any sampled face point, and
// its contact point must lie on the polygon boundary within the strip.
double TravelToSegment(Vec2 p, Vec2 a, Vec2 s0, Vec2 s1) {
  // Ray p + tau a against segment s0 s1; +inf if it misses.
  const Vec2 e = s1 - s0;
  const double den = Cross(a, e);
  if (den == 0) return INFINITY;
  const Vec2 w = s0 - p;
  const double tau = Cross(w, e) / den;
  const double t = Cross(w, a) / den;
  if (t < 0 || t > 1) return INFINITY;
  return tau;
}

TEST(FirstContactTest, MatchesDenseSamplingOnRandomStarPolygons) {
  std::mt19937_64 rng(20260112);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 5 + static_cast<int>(unit(rng) * 20);
    std::vector<Vec2> v;
    for (int i = 0; i < n; ++i) {
      const double ang = 2 * std::numbers::pi * (i + 0.2 + 0.6 * unit(rng)) / n;
      const double rad = 0.3 + unit(rng);  // star-shaped about 0: simple, CCW, non-convex
      v.emplace_back(rad * std::cos(ang), rad * std::sin(ang));
    }
    const double dir = 2 * std::numbers::pi * unit(rng);
    const Vec2 a(std::cos(dir), std::sin(dir));
    const Grasp g = MakeGrasp(-3 * a + (unit(rng) - 0.5) * 2 * LeftPerp(a), a,
                              unit(rng) < 0.5 ? -1 : +1);
    const double w = 0.1 + unit(rng);
    const FirstContact c = FindFirstContact(v, g, w);
    double sampled = INFINITY;
    constexpr int kSamples = 400;
    for (int k = 0; k <= kSamples; ++k) {
      const Vec2 start = g.p_P + (w * k / kSamples) * g.jaw_dir_P();
      for (int i = 0; i < n; ++i) {
        sampled = std::min(sampled, TravelToSegment(start, a, v[static_cast<size_t>(i)],
                                                    v[static_cast<size_t>((i + 1) % n)]));
      }
    }
    if (sampled == INFINITY) {
      // No sampled face point hits; the true strip may still graze a vertex between samples.
      if (c.kind != FirstContact::Kind::kNone) {
        EXPECT_GE(c.u, 0.0);
        EXPECT_LE(c.u, w);
      }
      continue;
    }
    ASSERT_NE(c.kind, FirstContact::Kind::kNone) << "trial " << trial;
    EXPECT_LE(c.travel, sampled + 1e-12) << "trial " << trial;
    // Sampling resolution: a face point within w/kSamples of the contact reaches the
    // boundary within that lateral offset times the steepest edge slope; stay loose.
    EXPECT_GE(c.travel, sampled - 0.05) << "trial " << trial;
    EXPECT_GE(c.u, -kEps);
    EXPECT_LE(c.u, w + kEps);
    const Vec2 face_pt = g.p_P + c.travel * a + c.u * g.jaw_dir_P();
    EXPECT_NEAR((face_pt - c.q_P).norm(), 0.0, 1e-9) << "trial " << trial;
  }
}

}  // namespace
}  // namespace tolgrasp
