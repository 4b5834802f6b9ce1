#include "core/tolerance.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace tolgrasp {
namespace {

using ::testing::HasSubstr;

TEST(ToleranceTest, IsotropicIsSigmaSquaredIdentity) {
  ToleranceModel t = ToleranceModel::Isotropic(5, 0.5, 2.0);
  ASSERT_EQ(t.vertex_covariance.size(), 5u);
  for (const Mat2& c : t.vertex_covariance) EXPECT_EQ(c, 0.25 * Mat2::Identity());
  EXPECT_EQ(t.com_covariance, 4.0 * Mat2::Identity());
  EXPECT_FALSE(t.com_at_centroid);
  EXPECT_FALSE(t.IsZero());
  EXPECT_TRUE(ValidateTolerance(t, 5).ok());
}

TEST(ToleranceTest, PaperPresetIsLiteralVariance) {
  // r_max = 100 (pixel units): vertex variance 20, C variance 70.
  ToleranceModel t = ToleranceModel::PaperPreset(3, 100.0);
  for (const Mat2& c : t.vertex_covariance) EXPECT_EQ(c, 20.0 * Mat2::Identity());
  EXPECT_EQ(t.com_covariance, 70.0 * Mat2::Identity());
}

TEST(ToleranceTest, ZeroModel) {
  EXPECT_TRUE(ToleranceModel::Isotropic(4, 0, 0).IsZero());
  ToleranceModel t = ToleranceModel::Isotropic(4, 0, 0);
  t.vertex_covariance[2](1, 1) = 1e-30;
  EXPECT_FALSE(t.IsZero());
}

TEST(ToleranceTest, ValidationNamesTheField) {
  ToleranceModel t = ToleranceModel::Isotropic(3, 1, 1);
  EXPECT_THAT(ValidateTolerance(t, 4).message(),
              HasSubstr("tolerance.vertex_covariance: has 3 entries, the outline has 4"));
  t.vertex_covariance[1] << 1, 0, 0, -1;
  Status s = ValidateTolerance(t, 3);
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(s.message(),
            "tolerance.vertex_covariance[1]: not positive semi-definite: [[1, 0], [0, -1]] has "
            "eigenvalue -1");
  t = ToleranceModel::Isotropic(3, 1, 1);
  t.com_covariance << 1, 2, 0, 1;
  EXPECT_THAT(ValidateTolerance(t, 3).message(), HasSubstr("tolerance.com_covariance: not symmetric"));
  t.com_covariance << 1, 2, 2, 1;  // eigenvalues 3 and -1
  EXPECT_THAT(ValidateTolerance(t, 3).message(),
              HasSubstr("tolerance.com_covariance: not positive semi-definite"));
  t.com_covariance << NAN, 0, 0, 1;
  EXPECT_THAT(ValidateTolerance(t, 3).message(), HasSubstr("tolerance.com_covariance: not finite"));
}

TEST(ToleranceTest, SingularAndRoundedCovariancesAreAccepted) {
  ToleranceModel t = ToleranceModel::Isotropic(2, 1, 0);
  t.vertex_covariance[0] << 1, 1, 1, 1;  // rank 1: a tolerance along a line
  EXPECT_TRUE(ValidateTolerance(t, 2).ok());
  // A rank-1 covariance built by rotation carries rounding: still accepted.
  const Mat2 r = Eigen::Rotation2D<double>(0.3).toRotationMatrix();
  t.vertex_covariance[1] = r * Eigen::Vector2d(4.0, 0.0).asDiagonal() * r.transpose();
  EXPECT_TRUE(ValidateTolerance(t, 2).ok()) << ValidateTolerance(t, 2).message();
}

}  // namespace
}  // namespace tolgrasp
