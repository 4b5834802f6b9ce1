// import/arc: bulge -> arc on hand-checked cases, the chord count against the sagitta bound,
// and bounding boxes.
#include "import/arc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace tolgrasp {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(ArcFromBulge, QuarterCircleCounterClockwise) {
  // (1, 0) -> (0, 1) counter-clockwise about the origin: sweep 90 deg, bulge tan(22.5 deg).
  const Arc arc = ArcFromBulge(Vec2(1, 0), Vec2(0, 1), std::tan(kPi / 8));
  EXPECT_NEAR(arc.center.x(), 0, 1e-15);
  EXPECT_NEAR(arc.center.y(), 0, 1e-15);
  EXPECT_NEAR(arc.radius, 1, 1e-15);
  EXPECT_NEAR(arc.start, 0, 1e-15);
  EXPECT_NEAR(arc.sweep, kPi / 2, 1e-15);
  EXPECT_NEAR((arc.End() - Vec2(0, 1)).norm(), 0, 1e-15);
}

TEST(ArcFromBulge, NegativeBulgeIsClockwiseAndHalfCircleHasCentreOnTheChord) {
  // (0, 0) -> (2, 0) clockwise half circle: bulge -1, centre (1, 0), passes (1, 1).
  const Arc arc = ArcFromBulge(Vec2(0, 0), Vec2(2, 0), -1.0);
  EXPECT_NEAR((arc.center - Vec2(1, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(arc.radius, 1, 1e-15);
  EXPECT_NEAR(arc.sweep, -kPi, 1e-15);
  EXPECT_NEAR((arc.PointAt(arc.start + arc.sweep / 2) - Vec2(1, 1)).norm(), 0, 1e-15);
}

TEST(ArcFromBulge, MajorArc) {
  // bulge 2: sweep 4 atan 2 = 253.7 deg; the centre lies right of the chord a -> b.
  const Vec2 a(0, 0), b(4, 0);
  const Arc arc = ArcFromBulge(a, b, 2.0);
  EXPECT_NEAR(arc.sweep, 4 * std::atan(2.0), 1e-15);
  EXPECT_LT(arc.center.y(), 0);
  EXPECT_NEAR((arc.Start() - a).norm(), 0, 1e-14);
  EXPECT_NEAR((arc.End() - b).norm(), 0, 1e-14);
  // r = c (1 + b^2) / (4 |b|) = 4 * 5 / 8.
  EXPECT_NEAR(arc.radius, 2.5, 1e-15);
}

TEST(ArcFromDegrees, CounterClockwiseAcrossZeroAndFullCircle) {
  const Arc arc = ArcFromDegrees(Vec2(0, 0), 2, 270, 90);  // through 0 degrees
  EXPECT_NEAR(arc.sweep, kPi, 1e-15);
  EXPECT_NEAR((arc.PointAt(arc.start + arc.sweep / 2) - Vec2(2, 0)).norm(), 0, 1e-15);
  EXPECT_TRUE(ArcFromDegrees(Vec2(0, 0), 2, 30, 30).IsFullCircle());
}

TEST(ArcChordCount, SagittaWithinToleranceAndMinimal) {
  for (double r : {0.5, 3.0, 10.0, 250.0}) {
    for (double t : {1e-4, 1e-3, 0.01, 0.2}) {
      for (double sweep : {0.1, kPi / 2, kPi, 1.5 * kPi, 2 * kPi}) {
        const Arc arc{Vec2(1, 2), r, 0.3, sweep};
        Result<std::size_t> n = ArcChordCount(arc, t);
        ASSERT_TRUE(n.ok());
        const double angle = sweep / static_cast<double>(*n);
        EXPECT_LE(r * (1 - std::cos(angle / 2)), t * (1 + 1e-12)) << r << " " << t << " " << sweep;
        EXPECT_LE(angle, kMaxChordAngle + 1e-15);
        if (*n > 1 && angle * static_cast<double>(*n) / static_cast<double>(*n - 1) <=
                          kMaxChordAngle) {
          // One chord fewer would exceed the tolerance.
          const double wider = sweep / static_cast<double>(*n - 1);
          EXPECT_GT(r * (1 - std::cos(wider / 2)), t * (1 - 1e-12));
        }
      }
    }
  }
  // A full circle has at least 3 chords, a half circle 2, even with a huge tolerance.
  EXPECT_EQ(*ArcChordCount(Arc{Vec2(0, 0), 1, 0, 2 * kPi}, 100.0), 3u);
  EXPECT_EQ(*ArcChordCount(Arc{Vec2(0, 0), 1, 0, kPi}, 100.0), 2u);
  // Far below any drawing's precision: an error naming the tolerance.
  Result<std::size_t> absurd = ArcChordCount(Arc{Vec2(0, 0), 1000, 0, 2 * kPi}, 1e-15);
  ASSERT_FALSE(absurd.ok());
  EXPECT_EQ(absurd.status().message().rfind("chord tolerance: 1e-15", 0), 0u)
      << absurd.status().message();
}

TEST(ArcInteriorPoints, OnTheCircleInOrder) {
  const Arc arc{Vec2(3, -1), 5, kPi / 2, -kPi};  // clockwise half circle, top to bottom
  const std::vector<Vec2> points = ArcInteriorPoints(arc, 4);
  ASSERT_EQ(points.size(), 3u);
  for (const Vec2& p : points) EXPECT_NEAR((p - arc.center).norm(), 5, 1e-14);
  EXPECT_NEAR((points[1] - Vec2(8, -1)).norm(), 0, 1e-14);  // clockwise from the top: +x side
  EXPECT_TRUE(ArcInteriorPoints(arc, 1).empty());
}

TEST(ArcBounds, IncludesTheAxisExtremesPassed) {
  Vec2 lo, hi;
  ArcBounds(Arc{Vec2(0, 0), 1, -kPi / 4, kPi / 2}, &lo, &hi);  // through +x only
  EXPECT_NEAR(hi.x(), 1, 1e-15);
  EXPECT_NEAR(lo.x(), std::cos(kPi / 4), 1e-15);
  EXPECT_NEAR(hi.y(), std::sin(kPi / 4), 1e-15);
  ArcBounds(Arc{Vec2(0, 0), 1, kPi / 4, -kPi / 2}, &lo, &hi);  // clockwise through +x too
  EXPECT_NEAR(hi.x(), 1, 1e-15);
  ArcBounds(Arc{Vec2(2, 3), 1, 0, 2 * kPi}, &lo, &hi);
  EXPECT_NEAR((lo - Vec2(1, 2)).norm(), 0, 1e-15);
  EXPECT_NEAR((hi - Vec2(3, 4)).norm(), 0, 1e-15);
}

}  // namespace
}  // namespace tolgrasp
