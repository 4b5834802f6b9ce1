#include "core/polygon.h"

#include <chrono>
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

std::vector<Vec2> Square() { return {{0, 0}, {1, 0}, {1, 1}, {0, 1}}; }

// Brute force over all edge pairs with the obvious definition (the model for the fast check).
bool BruteForceSimple(const std::vector<Vec2>& v) {
  const std::size_t n = v.size();
  if (n < 3) return false;
  auto on_segment = [](const Vec2& a, const Vec2& b, const Vec2& q) {
    return Orientation(a, b, q) == 0 && std::min(a.x(), b.x()) <= q.x() &&
           q.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= q.y() &&
           q.y() <= std::max(a.y(), b.y());
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 &a = v[i], &b = v[(i + 1) % n];
    if (a == b) return false;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const Vec2 &c = v[j], &d = v[(j + 1) % n];
      const bool adjacent = (j + 1) % n == i || (i + 1) % n == j;
      if (adjacent) {
        // Only the shared vertex may be common: the far end of one must not lie on the other.
        const Vec2& far = (i + 1) % n == j ? d : c;
        if (on_segment(a, b, far)) return false;
        continue;
      }
      const int o1 = Orientation(a, b, c), o2 = Orientation(a, b, d);
      const int o3 = Orientation(c, d, a), o4 = Orientation(c, d, b);
      if (o1 * o2 < 0 && o3 * o4 < 0) return false;
      if (on_segment(a, b, c) || on_segment(a, b, d) || on_segment(c, d, a) ||
          on_segment(c, d, b)) {
        return false;
      }
    }
  }
  return true;
}

TEST(PolygonTest, SquareMeasures) {
  Result<Polygon> p = Polygon::Make(Square());
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->size(), 4u);
  EXPECT_DOUBLE_EQ(p->Area(), 1.0);
  EXPECT_TRUE(p->Centroid().isApprox(Vec2(0.5, 0.5)));
  EXPECT_DOUBLE_EQ(p->Perimeter(), 4.0);
  EXPECT_DOUBLE_EQ(p->Diameter(), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(p->MaxRadius(), std::sqrt(0.5));
  EXPECT_EQ(p->vertex(5), p->vertex(1));
}

TEST(PolygonTest, ClockwiseInputIsReversedAndKeptMapsBack) {
  std::vector<Vec2> cw = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  std::vector<int> kept;
  Result<Polygon> p = Polygon::Make(cw, "part.vertices", {}, &kept);
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_GT(p->Area(), 0);
  ASSERT_EQ(kept.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(p->vertex(i), cw[static_cast<std::size_t>(kept[i])]);
  }
  EXPECT_THAT(kept, ElementsAre(3, 2, 1, 0));
}

TEST(PolygonTest, TooFewVertices) {
  Result<Polygon> p = Polygon::Make({{0, 0}, {1, 0}}, "part.vertices");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), Status::Code::kInvalidArgument);
  EXPECT_THAT(p.status().message(), HasSubstr("part.vertices: a polygon needs at least 3"));
}

TEST(PolygonTest, NonFiniteNamesIndexAndValue) {
  std::vector<Vec2> v = Square();
  v[2] = Vec2(1, std::nan(""));
  Result<Polygon> p = Polygon::Make(v, "part.vertices");
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.status().message(), HasSubstr("part.vertices[2]: not finite: (1, nan)"));
}

TEST(PolygonTest, LimitsAreEnforced) {
  std::vector<Vec2> v = Square();
  v[1] = Vec2(2e9, 0);
  Result<Polygon> p = Polygon::Make(v, "part.vertices");
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.status().message(), HasSubstr("part.vertices[1]: (2e+09, 0) exceeds"));
  PolygonLimits limits;
  limits.max_vertices = 3;
  Result<Polygon> q = Polygon::Make(Square(), "part.vertices", limits);
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.status().code(), Status::Code::kResourceExhausted);
  EXPECT_THAT(q.status().message(), HasSubstr("4 vertices exceed the limit of 3"));
}

TEST(PolygonTest, RepeatedVertexAnywhere) {
  // Vertex 3 repeats vertex 1; not consecutive.
  Result<Polygon> p =
      Polygon::Make({{0, 0}, {2, 0}, {3, 1}, {2, 0}, {0, 2}}, "part.vertices");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().message(), "part.vertices[3]: repeats vertex 1 at (2, 0)");
  Result<Polygon> q = Polygon::Make({{0, 0}, {1, 0}, {1, 0}, {0, 1}}, "part.vertices");
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.status().message(), "part.vertices[2]: repeats vertex 1 at (1, 0)");
}

TEST(PolygonTest, SelfIntersectionNamesEdges) {
  Result<Polygon> p = Polygon::Make({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, "part.vertices");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().message(), "part.vertices: self-intersecting: edge 0-1 crosses edge 2-3");
  // A vertex touching a non-adjacent edge is not simple either.
  Result<Polygon> q = Polygon::Make({{0, 0}, {4, 0}, {4, 4}, {2, 0.0}, {0, 4}}, "part.vertices");
  EXPECT_FALSE(q.ok());
  // A spike folding back along its own edge.
  Result<Polygon> r = Polygon::Make({{0, 0}, {2, 0}, {1, 0}, {1, 1}}, "part.vertices");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr("edge 1-2 folds back over edge 0-1"));
}

TEST(PolygonTest, CollinearVerticesAreMerged) {
  std::vector<int> kept;
  Result<Polygon> p =
      Polygon::Make({{0, 0}, {1, 0}, {2, 0}, {2, 2}, {1, 2}, {0, 2}}, "v", {}, &kept);
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->size(), 4u);
  EXPECT_THAT(kept, ElementsAre(0, 2, 3, 5));
  // Within the scale-relative tolerance: merged; a real (1e-6 relative) bend: kept.
  Result<Polygon> tiny = Polygon::Make({{0, 0}, {50, 1e-10}, {100, 0}, {100, 100}, {0, 100}});
  ASSERT_TRUE(tiny.ok());
  EXPECT_EQ(tiny->size(), 4u);
  Result<Polygon> bend = Polygon::Make({{0, 0}, {50, 1e-4}, {100, 0}, {100, 100}, {0, 100}});
  ASSERT_TRUE(bend.ok());
  EXPECT_EQ(bend->size(), 5u);
  // All collinear: no polygon left.
  Result<Polygon> line = Polygon::Make({{0, 0}, {1, 1e-12}, {2, 0}});
  EXPECT_FALSE(line.ok());
}

TEST(PolygonTest, OrientationIsExact) {
  // Classic near-degenerate configuration where a naive determinant gives inconsistent signs.
  const Vec2 a(0.5, 0.5), b(12, 12), c(24, 24);
  EXPECT_EQ(Orientation(a, b, c), 0);
  const Vec2 c_up(24, std::nextafter(24.0, 25.0));
  EXPECT_EQ(Orientation(a, b, c_up), 1);
  EXPECT_EQ(Orientation(a, c_up, b), -1);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> ulps(-8, 8);
  for (int t = 0; t < 20000; ++t) {
    Vec2 p(0.5, 0.5), q(12.0, 12.0), r(24.0, 24.0);
    for (Vec2* x : {&p, &q, &r}) {
      for (int d = 0; d < 2; ++d) {
        double& coord = (*x)[d];
        const int steps = ulps(rng);
        for (int s = 0; s < std::abs(steps); ++s) coord = std::nextafter(coord, steps > 0 ? 1e9 : -1e9);
      }
    }
    const int o = Orientation(p, q, r);
    ASSERT_EQ(Orientation(q, r, p), o);
    ASSERT_EQ(Orientation(r, p, q), o);
    ASSERT_EQ(Orientation(q, p, r), -o);
  }
}

TEST(PolygonTest, AreaAndCentroidInvariantUnderRigidMotion) {
  std::vector<Vec2> l = {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 3}, {0, 3}};
  const double area = SignedArea(l);
  const Vec2 centroid = AreaCentroid(l);
  EXPECT_DOUBLE_EQ(area, 4 + 2);
  const double angle = 0.7;
  const Mat2 r = Eigen::Rotation2Dd(angle).toRotationMatrix();
  const Vec2 shift(1e5, -3e4);
  std::vector<Vec2> moved;
  for (const Vec2& v : l) moved.push_back(r * v + shift);
  EXPECT_NEAR(SignedArea(moved), area, 1e-9);
  EXPECT_TRUE(AreaCentroid(moved).isApprox(r * centroid + shift, 1e-12));
  std::vector<Vec2> mirrored;
  for (const Vec2& v : l) mirrored.push_back(Vec2(-v.x(), v.y()));
  EXPECT_DOUBLE_EQ(SignedArea(mirrored), -area);
}

TEST(PolygonTest, SimpleCheckMatchesBruteForceOnRandomPolygons) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  int simple = 0, not_simple = 0;
  for (int t = 0; t < 400; ++t) {
    // Star-shaped around the origin (simple), then jittered hard enough to break some, with
    // sizes on both sides of kSimpleCheckSmallN so both code paths are exercised.
    const std::size_t n = t % 2 == 0 ? 5 + static_cast<std::size_t>(t % 40)
                                     : 70 + static_cast<std::size_t>(t % 60);
    std::vector<Vec2> v;
    for (std::size_t i = 0; i < n; ++i) {
      const double theta = 2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
      const double radius = 1 + 0.5 * unit(rng);
      v.emplace_back(radius * std::cos(theta), radius * std::sin(theta));
    }
    const double jitter = (t % 4) * 0.15;
    for (Vec2& p : v) p += jitter * Vec2(unit(rng) - 0.5, unit(rng) - 0.5);
    if (t % 7 == 0) v[n / 2] = v[1];  // a repeated vertex
    const bool expected = BruteForceSimple(v);
    ASSERT_EQ(IsSimplePolygon(v), expected) << "t=" << t << " n=" << n;
    (expected ? simple : not_simple)++;
  }
  EXPECT_GT(simple, 50);
  EXPECT_GT(not_simple, 50);
}

TEST(PolygonTest, ConvexHullDropsInteriorAndCollinearPoints) {
  std::vector<Vec2> pts = {{0, 0}, {2, 0}, {1, 0}, {2, 2}, {0, 2}, {1, 1}, {0, 1}, {2, 2}};
  std::vector<Vec2> hull = ConvexHull(pts);
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_GT(SignedArea(hull), 0);
  EXPECT_THAT(hull, ElementsAre(Vec2(0, 0), Vec2(2, 0), Vec2(2, 2), Vec2(0, 2)));
  EXPECT_TRUE(InsideConvex(hull, Vec2(1, 0)));   // on the boundary
  EXPECT_TRUE(InsideConvex(hull, Vec2(1, 1)));
  EXPECT_FALSE(InsideConvex(hull, Vec2(2.5, 1)));
}

TEST(PolygonTest, InsideConvexHullMatchesHullTest) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> coord(-6, 6);  // integers: boundary cases are exact
  for (int t = 0; t < 3000; ++t) {
    const int n = 1 + t % 9;
    std::vector<Vec2> pts;
    for (int i = 0; i < n; ++i) pts.emplace_back(coord(rng), coord(rng));
    const Vec2 p(coord(rng) * 0.5, coord(rng) * 0.5);
    const std::vector<Vec2> hull = ConvexHull(pts);
    ASSERT_EQ(InsideConvexHull(pts, p), InsideConvex(hull, p)) << "t=" << t;
  }
}

TEST(PolygonTest, LargeOutlineIsValidatedQuickly) {
  std::vector<Vec2> v;
  const std::size_t n = 4096;
  for (std::size_t i = 0; i < n; ++i) {
    const double theta = 2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
    const double radius = 100 + 5 * std::sin(17 * theta);
    v.emplace_back(radius * std::cos(theta), radius * std::sin(theta));
  }
  const auto start = std::chrono::steady_clock::now();
  Result<Polygon> p = Polygon::Make(v);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->size(), n);
  EXPECT_LT(seconds, 2.0);
  // A crossing far along the list is still found by the sweep.
  std::swap(v[1000], v[1001]);
  std::swap(v[1000], v[3000]);
  Result<Polygon> bad = Polygon::Make(v, "part.vertices");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("self-intersecting"));
}

}  // namespace
}  // namespace tolgrasp
