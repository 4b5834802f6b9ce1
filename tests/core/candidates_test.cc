#include "core/candidates.h"

#include "core/first_contact.h"
#include "core/gripper.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace tolgrasp {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180;

Part MustPart(std::vector<Vec2> v, std::optional<Vec2> com = std::nullopt) {
  Result<Part> part = MakePart("test", std::move(v), com);
  EXPECT_TRUE(part.ok()) << part.status().message();
  return std::move(part).value();
}

// 10 x 4 rectangle with a 0.1-high bump on its bottom edge (vertices 1-3).
std::vector<Vec2> BumpedRectangle() {
  return {{0, 0}, {4, 0}, {5, 0.1}, {6, 0}, {10, 0}, {10, 4}, {0, 4}};
}

TEST(CandidatesTest, EvenAnglesIncludeZeroAndAreSymmetric) {
  const std::vector<double> a = EvenAngles(5, 15 * kDeg);
  ASSERT_EQ(a.size(), 5u);
  EXPECT_EQ(a[2], 0.0);
  EXPECT_EQ(a[0], -a[4]);
  EXPECT_EQ(a[1], -a[3]);
  EXPECT_DOUBLE_EQ(a[4], 15 * kDeg);
  EXPECT_DOUBLE_EQ(a[3], 7.5 * kDeg);
  EXPECT_THAT(EvenAngles(1, 1.0), ElementsAre(0.0));
  EXPECT_TRUE(EvenAngles(0, 1.0).empty());
}

TEST(CandidatesTest, RdpRemovesTheBumpAtLargeDistance) {
  const Part part = MustPart(BumpedRectangle());
  // The bump deviates 0.1 from the bottom edge: d = 0.2 removes it, d = 0.05 keeps it.
  EXPECT_THAT(FilterPolygonRdp(part.outline, 0.2), ElementsAre(0, 4, 5, 6));
  EXPECT_THAT(FilterPolygonRdp(part.outline, 0.05), ElementsAre(0, 1, 2, 3, 4, 5, 6));
  EXPECT_THAT(FilterPolygonRdp(part.outline, 0.0), ElementsAre(0, 1, 2, 3, 4, 5, 6));
}

TEST(CandidatesTest, RdpKeepsAPolygonWhenEverythingIsWithinDistance) {
  const Part part = MustPart(BumpedRectangle());
  const std::vector<int> s_c = FilterPolygonRdp(part.outline, 100.0);
  ASSERT_EQ(s_c.size(), 3u);  // the forced third vertex
  std::vector<Vec2> v;
  for (int i : s_c) v.push_back(part.outline.vertex(static_cast<std::size_t>(i)));
  EXPECT_GT(SignedArea(v), 0);
}

TEST(CandidatesTest, RdpPrefersTheOpeningWithFewestEdges) {
  // A rectangle with a shallow roof apex (0.2 above the chord). Openings at the two roof edges
  // keep the apex as a polyline endpoint (5 vertices); the others drop it (4): fewest wins.
  const Part part = MustPart({{0, 0}, {4, 0}, {8, 0}, {8, 4}, {4, 4.2}, {0, 4}});
  // Vertex 1 is collinear with 0 and 2 and was merged by Polygon::Make: outline has 5 vertices.
  ASSERT_EQ(part.outline.size(), 5u);
  const std::vector<int> s_c = FilterPolygonRdp(part.outline, 0.3);
  EXPECT_THAT(s_c, ElementsAre(0, 1, 2, 4));  // the roof apex (index 3, 0.2 high) is gone
}

TEST(CandidatesTest, ContactPointsOnARectangle) {
  // 4 x 2 rectangle: edges 4, 2, 4, 2, mean 3. rho = 1.5: long edges round(2) = 2 points,
  // short edges round(1) = 1 point, at cell centres (k + 1/2) / count.
  const Part part = MustPart({{0, 0}, {4, 0}, {4, 2}, {0, 2}});
  CandidateParams params;
  params.density = 1.5;
  params.angles = {0.0};
  Result<std::vector<Grasp>> grasps = GenerateCandidates(part, params);
  ASSERT_TRUE(grasps.ok()) << grasps.status().message();
  ASSERT_EQ(grasps->size(), 6u);
  const std::vector<Vec2> expected_p = {{1, 0}, {3, 0}, {4, 1}, {3, 2}, {1, 2}, {0, 1}};
  const std::vector<Vec2> expected_a = {{0, 1}, {0, 1}, {-1, 0}, {0, -1}, {0, -1}, {1, 0}};
  const std::vector<int> expected_edge = {0, 0, 1, 2, 2, 3};
  for (std::size_t i = 0; i < 6; ++i) {
    const Grasp& g = (*grasps)[i];
    EXPECT_TRUE(g.p_P.isApprox(expected_p[i], 1e-12)) << i << ": " << g.p_P.transpose();
    EXPECT_NEAR((g.a_P - expected_a[i]).norm(), 0, 1e-15) << i;
    EXPECT_EQ(g.edge, expected_edge[i]);
    EXPECT_EQ(g.edge_filtered, expected_edge[i]);
    EXPECT_EQ(g.side, +1);  // flush at phi = 0: the paper's fixed (left) side
    EXPECT_EQ(g.phi, 0.0);
  }
  params.both_sides_at_zero = true;
  Result<std::vector<Grasp>> both = GenerateCandidates(part, params);
  ASSERT_TRUE(both.ok());
  ASSERT_EQ(both->size(), 12u);
  EXPECT_EQ((*both)[0].side, +1);
  EXPECT_EQ((*both)[1].side, -1);
  EXPECT_EQ((*both)[0].p_P, (*both)[1].p_P);
  // Density 3: long edges 4 points at 0.5, 1.5, 2.5, 3.5; short edges 2.
  params.both_sides_at_zero = false;
  params.density = 3;
  Result<std::vector<Grasp>> dense = GenerateCandidates(part, params);
  ASSERT_TRUE(dense.ok());
  ASSERT_EQ(dense->size(), 12u);
  EXPECT_TRUE((*dense)[0].p_P.isApprox(Vec2(0.5, 0)));
  EXPECT_TRUE((*dense)[3].p_P.isApprox(Vec2(3.5, 0)));
  EXPECT_TRUE((*dense)[4].p_P.isApprox(Vec2(4, 0.5)));
}

TEST(CandidatesTest, ApproachAngleAndSideConvention) {
  const Part part = MustPart({{0, 0}, {4, 0}, {4, 2}, {0, 2}});
  CandidateParams params;
  params.density = 0.5;  // one point per edge
  params.angles = {-20 * kDeg, 0.0, 20 * kDeg};
  Result<std::vector<Grasp>> grasps = GenerateCandidates(part, params);
  ASSERT_TRUE(grasps.ok());
  ASSERT_EQ(grasps->size(), 12u);
  // Bottom edge, inward normal +y. Positive phi is clockwise: a = (sin phi, cos phi).
  const Grasp& minus = (*grasps)[0];
  const Grasp& plus = (*grasps)[2];
  EXPECT_TRUE(plus.a_P.isApprox(Vec2(std::sin(20 * kDeg), std::cos(20 * kDeg))));
  EXPECT_TRUE(minus.a_P.isApprox(Vec2(-std::sin(20 * kDeg), std::cos(20 * kDeg))));
  // phi > 0 tilts the jaw's left half into the part, so it extends to the right (-1).
  EXPECT_EQ(plus.side, -1);
  EXPECT_EQ(minus.side, +1);
  EXPECT_EQ((*grasps)[1].side, +1);
  for (const Grasp& g : *grasps) {
    const Vec2 n_edge = LeftPerp((part.outline.vertex(static_cast<std::size_t>(g.edge) + 1) -
                                  part.outline.vertex(static_cast<std::size_t>(g.edge)))
                                     .normalized());
    EXPECT_LE(g.jaw_dir_P().dot(n_edge), 1e-12);  // the jaw never enters the part beside p
    EXPECT_NEAR(g.a_P.norm(), 1.0, 1e-15);
    EXPECT_NEAR(std::acos(std::clamp(g.a_P.dot(n_edge), -1.0, 1.0)), std::abs(g.phi), 1e-12);
  }
}

TEST(CandidatesTest, FilteredEdgePointsMapToS0ByArcLength) {
  // d = 0.2 (filter_fraction * r_max): S_C = {0, 4, 5, 6}, edge lengths 10, 4, 10, 4, mean 7.
  // rho = 1.5 -> 2 points on the 10-long edges and 1 on the 4-long ones. The bottom S_C edge
  // replaced S_0 edges 0..3 of arc length 4 + 2 * sqrt(1.01) + 4.
  const Part part = MustPart(BumpedRectangle());
  CandidateParams params;
  params.filter_fraction = 0.2 / part.outline.MaxRadius();
  params.density = 1.5;
  params.angles = {0.0};
  Result<std::vector<Grasp>> grasps = GenerateCandidates(part, params);
  ASSERT_TRUE(grasps.ok()) << grasps.status().message();
  ASSERT_EQ(grasps->size(), 6u);
  const double arc = 8 + 2 * std::sqrt(1.01);
  const Grasp& first = (*grasps)[0];
  EXPECT_EQ(first.edge_filtered, 0);
  EXPECT_EQ(first.edge, 0);
  EXPECT_NEAR(first.p_P.x(), 0.25 * arc, 1e-12);
  EXPECT_EQ(first.p_P.y(), 0.0);
  const Grasp& second = (*grasps)[1];
  EXPECT_EQ(second.edge, 3);  // past the bump
  EXPECT_NEAR(second.p_P.x(), 6 + (0.75 * arc - 4 - 2 * std::sqrt(1.01)), 1e-12);
  // The approach normal is the S_C edge's, not the touched S_0 edge's.
  EXPECT_EQ(first.a_P, Vec2(0, 1));
  EXPECT_EQ((*grasps)[2].edge_filtered, 1);
}

TEST(CandidatesTest, TiltedS0EdgeUnderFilteredNormalPicksTheNonPenetratingSide) {
  // Bump vertices 1-3 with a taller bump (0.5) but d = 0.6 removes it; at phi = 0 a contact on
  // the bump's rising flank (S_0 edge 1) is not flush: the jaw must extend away from the flank.
  const Part part = MustPart({{0, 0}, {4, 0}, {5, 0.5}, {6, 0}, {10, 0}, {10, 4}, {0, 4}});
  CandidateParams params;
  params.filter_fraction = 0.6 / part.outline.MaxRadius();
  params.density = 7;  // many points, some on the flanks
  params.angles = EvenAngles(5, 15 * kDeg);
  Result<std::vector<Grasp>> grasps = GenerateCandidates(part, params);
  ASSERT_TRUE(grasps.ok());
  int on_flank = 0;
  for (const Grasp& g : *grasps) {
    const Vec2 n_edge = LeftPerp((part.outline.vertex(static_cast<std::size_t>(g.edge) + 1) -
                                  part.outline.vertex(static_cast<std::size_t>(g.edge)))
                                     .normalized());
    EXPECT_LE(g.jaw_dir_P().dot(n_edge), 1e-12);
    if (g.edge == 1 && g.phi == 0) {
      ++on_flank;
      // Flank rises to the right (n_edge points up-left): the jaw extends to the right (-1).
      EXPECT_EQ(g.side, -1);
    }
  }
  EXPECT_GT(on_flank, 0);
}

TEST(CandidatesTest, JawCornerIsTheFirstContactOnConvexParts) {
  // The side rule and f_C agree: on a convex nominal part every tilted grasp's jaw corner
  // (u = 0) touches p_P first, at zero travel; phi = 0 grasps lie flush on p_P's edge.
  for (const std::vector<Vec2>& outline :
       {std::vector<Vec2>{{0, 0}, {4, 0}, {4, 2}, {0, 2}},
        std::vector<Vec2>{{0, 0}, {3, -1}, {6, 0}, {7, 3}, {3, 5}, {-1, 3}}}) {
    const Part part = MustPart(outline);
    const double w = DefaultGripperWidth(part.outline.Diameter());
    CandidateParams params;
    params.density = 3;
    params.angles = EvenAngles(5, 15 * kDeg);
    params.both_sides_at_zero = true;
    Result<std::vector<Grasp>> grasps = GenerateCandidates(part, params);
    ASSERT_TRUE(grasps.ok());
    for (const Grasp& g : *grasps) {
      const FirstContact c = FindFirstContact(part.outline.vertices(), g, w);
      EXPECT_NEAR(c.travel, 0, 1e-9);
      EXPECT_EQ(c.edge, g.edge);
      if (g.phi == 0) {
        EXPECT_EQ(c.kind, FirstContact::Kind::kFlush);
        EXPECT_NEAR(c.u_lo, 0, 1e-9);
      } else {
        EXPECT_EQ(c.kind, FirstContact::Kind::kCornerOnEdge) << g.phi;
        EXPECT_EQ(c.u, 0.0);
        EXPECT_TRUE((c.q_P - g.p_P).norm() < 1e-9);
      }
    }
  }
}

TEST(CandidatesTest, InvariantUnderRigidMotion) {
  const std::vector<Vec2> l = {{0, 0}, {6, 0}, {6, 1}, {1, 1}, {1, 4}, {0, 4}};
  const Mat2 r = Eigen::Rotation2D<double>(1.1).toRotationMatrix();
  const Vec2 shift(-30, 12);
  std::vector<Vec2> moved;
  for (const Vec2& v : l) moved.push_back(r * v + shift);
  CandidateParams params;
  params.density = 3;
  params.angles = EvenAngles(5, 15 * kDeg);
  Result<std::vector<Grasp>> a = GenerateCandidates(MustPart(l), params);
  Result<std::vector<Grasp>> b = GenerateCandidates(MustPart(moved), params);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) {
    EXPECT_TRUE(((*b)[i].p_P - (r * (*a)[i].p_P + shift)).norm() < 1e-9) << i;
    EXPECT_TRUE(((*b)[i].a_P - r * (*a)[i].a_P).norm() < 1e-12) << i;
    EXPECT_EQ((*b)[i].side, (*a)[i].side);
    EXPECT_EQ((*b)[i].edge, (*a)[i].edge);
  }
}

TEST(CandidatesTest, InvariantUnderVertexRelabelling) {
  // Starting the outline at another vertex only rotates the candidate list (d_C = 0).
  const std::vector<Vec2> l = {{0, 0}, {6, 0}, {6, 1}, {1, 1}, {1, 4}, {0, 4}};
  std::vector<Vec2> rotated(l.begin() + 2, l.end());
  rotated.insert(rotated.end(), l.begin(), l.begin() + 2);
  CandidateParams params;
  params.density = 2.5;
  params.angles = EvenAngles(3, 10 * kDeg);
  Result<std::vector<Grasp>> a = GenerateCandidates(MustPart(l), params);
  Result<std::vector<Grasp>> b = GenerateCandidates(MustPart(rotated), params);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  // Edge 2 of `l` is edge 0 of `rotated`: find where b's list starts in a's.
  std::size_t offset = 0;
  while (offset < a->size() && (*a)[offset].edge != 2) ++offset;
  for (std::size_t i = 0; i < b->size(); ++i) {
    const Grasp& ga = (*a)[(offset + i) % a->size()];
    const Grasp& gb = (*b)[i];
    EXPECT_TRUE((ga.p_P - gb.p_P).norm() < 1e-12) << i;
    EXPECT_TRUE((ga.a_P - gb.a_P).norm() < 1e-15) << i;
    EXPECT_EQ(ga.side, gb.side);
    EXPECT_EQ((ga.edge + 4) % 6, gb.edge);
  }
}

TEST(CandidatesTest, UnreachableContactsInsideASlotAreDroppedWhenAWidthIsGiven) {
  // U-channel 6 x 4 with a 4-wide, 3-deep slot: inner arm walls are edges 3 (x = 5) and 5
  // (x = 1), the slot floor edge 4 (y = 1). A jaw approaching an inner arm wall along -x or +x
  // from infinity hits the opposite arm's OUTER wall first, so every pose on edges 3 and 5 is
  // unreachable. The slot floor is reachable from above by a jaw narrower than the slot (the
  // point at x = 3 with a jaw of width 1 extending to x = 2 or 4 touches only the floor) but
  // not by a jaw of width 5 (it would land on the arm tips at y = 4 first).
  const Part part = MustPart({{0, 0}, {6, 0}, {6, 4}, {5, 4}, {5, 1}, {1, 1}, {1, 4}, {0, 4}},
                             Vec2(3, 2));
  CandidateParams params;
  params.density = 1.5;
  params.angles = {0.0};
  auto count_on = [&](double width, std::vector<int> edges) {
    params.reachable_width = width;
    Result<std::vector<Grasp>> grasps = GenerateCandidates(part, params);
    EXPECT_TRUE(grasps.ok());
    int count = 0;
    for (const Grasp& g : *grasps) {
      for (int e : edges) count += (g.edge == e);
      if (width > 0) {  // every kept pose touches the nominal part at p first
        const FirstContact contact = FindFirstContact(part.outline.vertices(), g, width);
        EXPECT_NEAR(contact.travel, 0.0, 1e-9) << "edge " << g.edge;
      }
    }
    return count;
  };
  EXPECT_GT(count_on(0.0, {3, 5}), 0);   // width 0: every pose is kept
  EXPECT_EQ(count_on(1.0, {3, 5}), 0);   // inner arm walls: never reachable
  EXPECT_GT(count_on(1.0, {4}), 0);      // slot floor: reachable by a narrow jaw
  EXPECT_EQ(count_on(5.0, {4}), 0);      // ... not by a wide one
  EXPECT_GT(count_on(5.0, {0, 1, 2, 6, 7}), 0);  // outer walls stay
}

TEST(CandidatesTest, ErrorsNameTheField) {
  const Part part = MustPart({{0, 0}, {4, 0}, {4, 2}, {0, 2}});
  CandidateParams params;
  params.angles = {0.0};
  params.density = 0;
  EXPECT_EQ(GenerateCandidates(part, params).status().message(),
            "candidates.density: must be finite and > 0, got 0");
  params.density = 1.5;
  params.angles = {0.0, 2.0};
  EXPECT_THAT(GenerateCandidates(part, params).status().message(),
              HasSubstr("candidates.angles[1]: must be in (-pi/2, pi/2) radians, got 2"));
  params.angles = {0.1, 0.1};
  EXPECT_THAT(GenerateCandidates(part, params).status().message(),
              HasSubstr("candidates.angles[1]: repeats candidates.angles[0]"));
  params.angles = {};
  EXPECT_THAT(GenerateCandidates(part, params).status().message(),
              HasSubstr("candidates.angles: needs at least one"));
  params.angles = {0.0};
  params.filter_fraction = -1;
  EXPECT_THAT(GenerateCandidates(part, params).status().message(),
              HasSubstr("candidates.filter: must be finite and >= 0, got -1"));
}

TEST(CandidatesTest, TooManyCandidatesIsResourceExhausted) {
  const Part part = MustPart({{0, 0}, {4, 0}, {4, 2}, {0, 2}});
  CandidateParams params;
  params.angles = EvenAngles(5, 15 * kDeg);
  params.density = 1.5;  // 6 points x 5 angles = 30
  CandidateLimits limits;
  limits.max_candidates = 29;
  Result<std::vector<Grasp>> r = GenerateCandidates(part, params, limits);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kResourceExhausted);
  EXPECT_THAT(r.status().message(), HasSubstr("exceed the limit of 29"));
  limits.max_candidates = 30;
  EXPECT_TRUE(GenerateCandidates(part, params, limits).ok());
  params.density = 1e300;  // must not overflow into a small count
  EXPECT_EQ(GenerateCandidates(part, params).status().code(), Status::Code::kResourceExhausted);
}


// Issue 9 section 5: the candidate limit applies to the candidates kept after the
// reachability filter (what is evaluated), not to the raw poses. A U-channel whose slot hides
// many contact points: raw R poses, K < R reachable. max_candidates = K succeeds (before, R > K
// failed); K - 1 fails naming the exact count K and the limit; the raw-pose guard names its own.
TEST(CandidatesTest, LimitAppliesToReachableCandidates) {
  const Part part =
      MustPart({{0, 0}, {10, 0}, {10, 8}, {7, 8}, {7, 2}, {3, 2}, {3, 8}, {0, 8}});
  CandidateParams params;
  params.angles = EvenAngles(5, 15 * kDeg);
  params.density = 6;
  const std::size_t raw = GenerateCandidates(part, params).value().size();
  params.reachable_width = 2.0;
  const std::size_t reachable = GenerateCandidates(part, params).value().size();
  ASSERT_LT(reachable, raw);
  ASSERT_GT(reachable, 10u);
  CandidateLimits limits;
  limits.max_candidates = reachable;
  Result<std::vector<Grasp>> ok = GenerateCandidates(part, params, limits);
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(ok->size(), reachable);
  limits.max_candidates = reachable - 1;
  Result<std::vector<Grasp>> over = GenerateCandidates(part, params, limits);
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.status().code(), Status::Code::kResourceExhausted);
  EXPECT_THAT(over.status().message(),
              HasSubstr(std::to_string(reachable) + " reachable candidate grasps exceed the "
                        "limit of " + std::to_string(reachable - 1)));
  // The raw-pose guard (default 16 x the limit) counts poses before the filter.
  limits.max_candidates = reachable;
  limits.max_raw_poses = raw - 1;
  Result<std::vector<Grasp>> raw_over = GenerateCandidates(part, params, limits);
  ASSERT_FALSE(raw_over.ok());
  EXPECT_EQ(raw_over.status().code(), Status::Code::kResourceExhausted);
  EXPECT_THAT(raw_over.status().message(),
              HasSubstr(std::to_string(raw) + " or more poses to examine"));
  EXPECT_THAT(raw_over.status().message(), HasSubstr("limit of " + std::to_string(raw - 1)));
  limits.max_raw_poses = raw;
  EXPECT_TRUE(GenerateCandidates(part, params, limits).ok());
  EXPECT_EQ(CandidateLimits{}.RawPoseLimit(), 16u * 200000u);
}


// Issue 9 section 5: FilterPolygonRdp (bounding-box branch and bound) gives exactly the
// reference's (linear scans) vertex list on random star-shaped outlines of 3-250 vertices
// (smooth, noisy, and with exact integer coordinates where distances tie) and several d, and on
// the example-like shapes with their many exact ties.
std::vector<Vec2> RandomStar(std::mt19937_64& rng, std::size_t n, int style) {
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Vec2> v;
  const double phase = unit(rng) * 6.28;
  for (std::size_t i = 0; i < n; ++i) {
    const double ang = 2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
    double rad = 10 + 3 * std::sin(3 * ang + phase) + (style == 1 ? 2 * unit(rng) : 0.3 * unit(rng));
    Vec2 p(rad * std::cos(ang), rad * std::sin(ang));
    if (style == 2) p = Vec2(std::round(4 * p.x()), std::round(4 * p.y()));
    v.push_back(p);
  }
  return v;
}

TEST(CandidatesTest, FastRdpMatchesReferenceOnRandomOutlines) {
  std::mt19937_64 rng(90210);
  int compared = 0, nontrivial = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int style = trial % 3;
    const std::size_t n = 3 + static_cast<std::size_t>(rng() % 250);
    Result<Polygon> poly = Polygon::Make(RandomStar(rng, n, style));
    if (!poly.ok()) continue;  // rounding made a repeated or self-touching outline
    for (const double frac : {0.0, 0.01, 0.09, 0.3}) {
      const double d = frac * poly->MaxRadius();
      const std::vector<int> fast = FilterPolygonRdp(*poly, d);
      const std::vector<int> ref = FilterPolygonRdpReference(*poly, d);
      ASSERT_EQ(fast, ref) << "trial " << trial << " n " << poly->size() << " d " << d;
      ++compared;
      if (fast.size() < poly->size()) ++nontrivial;
    }
  }
  EXPECT_GT(compared, 500);
  EXPECT_GT(nontrivial, 300);
}

// One large traced-style outline (2,048 vertices: the reference takes ~0.1 s).
TEST(CandidatesTest, FastRdpMatchesReferenceOnLargeOutline) {
  std::mt19937_64 rng(4096);
  const Polygon poly = Polygon::Make(RandomStar(rng, 2048, 0)).value();
  for (const double frac : {0.01, 0.09}) {
    const double d = frac * poly.MaxRadius();
    const std::vector<int> fast = FilterPolygonRdp(poly, d);
    EXPECT_LT(fast.size(), poly.size() / 2);
    EXPECT_EQ(fast, FilterPolygonRdpReference(poly, d)) << "d " << d;
  }
}

TEST(CandidatesTest, FastRdpMatchesReferenceOnTiedShapes) {
  // Axis-aligned brackets and a regular polygon: many vertices at exactly equal distances.
  const std::vector<std::vector<Vec2>> shapes = {
      {{0, 0}, {10, 0}, {10, 2}, {2, 2}, {2, 10}, {0, 10}},
      {{0, 0}, {10, 0}, {10, 8}, {7, 8}, {7, 2}, {3, 2}, {3, 8}, {0, 8}},
      {{0, 0}, {4, 0}, {4, 1}, {6, 1}, {6, 0}, {10, 0}, {10, 4}, {0, 4}},
  };
  std::vector<Vec2> regular;
  for (int i = 0; i < 64; ++i) {
    regular.emplace_back(std::cos(2 * std::numbers::pi * i / 64), std::sin(2 * std::numbers::pi * i / 64));
  }
  std::vector<std::vector<Vec2>> all = shapes;
  all.push_back(regular);
  for (const auto& v : all) {
    const Polygon poly = Polygon::Make(v).value();
    for (double frac = 0.0; frac < 1.0; frac += 0.01) {
      const double d = frac * poly.MaxRadius();
      ASSERT_EQ(FilterPolygonRdp(poly, d), FilterPolygonRdpReference(poly, d))
          << poly.size() << " vertices, d " << d;
    }
  }
}

}  // namespace
}  // namespace tolgrasp
