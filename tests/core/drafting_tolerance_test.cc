// core/drafting_tolerance and core/length_unit: ISO 2768-1 Table 1 at its range boundaries and
// profile-tolerance covariances checked on paper for a rectangle and a rotated rectangle.
#include "core/drafting_tolerance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "core/length_unit.h"

namespace tolgrasp {
namespace {

TEST(Iso2768, TableOneValuesAndRangeBoundaries) {
  // "0.5 up to 3", "over 3 up to 6", ...: a boundary size belongs to the lower range.
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kMedium, 0.5), 0.1);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kMedium, 3.0), 0.1);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kCoarse, 3.0), 0.2);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kCoarse, 3.0001), 0.3);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kFine, 30.0), 0.1);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kFine, 30.5), 0.15);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kMedium, 120.0), 0.3);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kMedium, 400.0), 0.5);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kCoarse, 1000.0), 2.0);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kVeryCoarse, 2000.0), 6.0);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kVeryCoarse, 4000.0), 8.0);
  EXPECT_EQ(Iso2768Deviation(Iso2768Class::kMedium, 3999.0), 2.0);
  // Not specified by the table.
  EXPECT_FALSE(Iso2768Deviation(Iso2768Class::kMedium, 0.4));
  EXPECT_FALSE(Iso2768Deviation(Iso2768Class::kMedium, 4000.1));
  EXPECT_FALSE(Iso2768Deviation(Iso2768Class::kFine, 2500));
  EXPECT_FALSE(Iso2768Deviation(Iso2768Class::kVeryCoarse, 2.0));
  EXPECT_EQ(Iso2768RangeUpper(100), 120.0);
}

TEST(LengthUnit, KnownNames) {
  EXPECT_EQ(MillimetresPerUnit("mm"), 1.0);
  EXPECT_EQ(MillimetresPerUnit("in"), 25.4);
  EXPECT_EQ(MillimetresPerUnit("inch"), 25.4);
  EXPECT_EQ(MillimetresPerUnit("m"), 1000.0);
  EXPECT_FALSE(MillimetresPerUnit("px"));
  EXPECT_FALSE(MillimetresPerUnit(""));
  EXPECT_EQ(KnownLengthUnits(), "mm, cm, dm, m, um, in, ft, mil");
}

Polygon Rectangle(double w, double h, double angle) {
  const Eigen::Rotation2Dd r(angle);
  std::vector<Vec2> v = {r * Vec2(0, 0), r * Vec2(w, 0), r * Vec2(w, h), r * Vec2(0, h)};
  Result<Polygon> p = Polygon::Make(v);
  EXPECT_TRUE(p.ok());
  return *p;
}

TEST(ProfileTolerance, RectangleCornersMoveAlongTheirDiagonals) {
  // Zone width T = 0.6: sigma = 0.1 along each corner's bisector, (+-1, +-1) / sqrt 2, zero
  // along the tangent: covariance 0.01 * n n^T = 0.005 [[1, sx sy], [sx sy, 1]].
  const Polygon rect = Rectangle(100, 20, 0);
  const std::vector<Mat2> c = ProfileCovariances(rect, 0.6);
  ASSERT_EQ(c.size(), 4u);
  const double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};  // (0,0), (100,0), (100,20), (0,20)
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(c[i](0, 0), 0.005, 1e-17) << i;
    EXPECT_NEAR(c[i](1, 1), 0.005, 1e-17) << i;
    EXPECT_NEAR(c[i](0, 1), 0.005 * s[i][0] * s[i][1], 1e-17) << i;
    EXPECT_EQ(c[i](0, 1), c[i](1, 0));
    EXPECT_NEAR(c[i].determinant(), 0, 1e-18) << i;  // rank one: no tangential spread
    const Vec2 n = VertexNormal(rect, i);
    EXPECT_NEAR(n.x(), s[i][0] / std::sqrt(2.0), 1e-15);
    EXPECT_NEAR(n.y(), s[i][1] / std::sqrt(2.0), 1e-15);
    // Variance along the normal is sigma^2 = (T / 6)^2, each edge normal sees half of it.
    EXPECT_NEAR(n.transpose() * c[i] * n, 0.01, 1e-17);
  }
  // A tangential sigma adds tangent_sigma^2 t t^T.
  const std::vector<Mat2> t = ProfileCovariances(rect, 0.6, 0.05);
  EXPECT_NEAR(t[0](0, 0), 0.005 + 0.00125, 1e-17);
  EXPECT_NEAR(t[0].determinant(), 0.01 * 0.0025, 1e-18);
}

TEST(ProfileTolerance, RotatedRectangleRotatesTheCovariances) {
  // R C R^T with the rectangle rotated by 30 degrees (the vertex order stays the same).
  const double angle = std::numbers::pi / 6;
  const Eigen::Rotation2Dd r(angle);
  const std::vector<Mat2> c0 = ProfileCovariances(Rectangle(100, 20, 0), 0.6);
  const std::vector<Mat2> c = ProfileCovariances(Rectangle(100, 20, angle), 0.6);
  for (std::size_t i = 0; i < 4; ++i) {
    const Mat2 expected = r.toRotationMatrix() * c0[i] * r.toRotationMatrix().transpose();
    EXPECT_LE((c[i] - expected).cwiseAbs().maxCoeff(), 1e-16) << i;
  }
  // On paper for corner (0, 0): n = R (-1, -1)/sqrt 2 = (-cos 30 + sin 30, -sin 30 - cos 30)/sqrt 2.
  const Vec2 n = Vec2(-std::cos(angle) + std::sin(angle), -std::sin(angle) - std::cos(angle)) /
                 std::sqrt(2.0);
  EXPECT_NEAR(c[0](0, 0), 0.01 * n.x() * n.x(), 1e-16);
  EXPECT_NEAR(c[0](0, 1), 0.01 * n.x() * n.y(), 1e-16);
  EXPECT_NEAR(c[0](1, 1), 0.01 * n.y() * n.y(), 1e-16);
}

TEST(ProfileTolerance, ReflexVertexNormalPointsOutOfThePart) {
  // L-bracket: the inner corner (12, 12) is reflex; its normal points into the notch.
  Result<Polygon> l = Polygon::Make({{0, 0}, {80, 0}, {80, 12}, {12, 12}, {12, 60}, {0, 60}});
  ASSERT_TRUE(l.ok());
  const Vec2 n = VertexNormal(*l, 3);
  EXPECT_NEAR(n.x(), 1 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(n.y(), 1 / std::sqrt(2.0), 1e-15);
}

}  // namespace
}  // namespace tolgrasp
