#include "core/gripper.h"

#include <cmath>

#include <gtest/gtest.h>

namespace tolgrasp {
namespace {

TEST(GripperTest, Validation) {
  EXPECT_TRUE(ValidateGripper({1.0, 0.7}).ok());
  EXPECT_TRUE(ValidateGripper({1.0, 0.0}).ok());  // frictionless is a valid (harsh) model
  EXPECT_EQ(ValidateGripper({0.0, 0.7}).message(), "gripper.width: must be finite and > 0, got 0");
  EXPECT_EQ(ValidateGripper({-3.0, 0.7}).message(),
            "gripper.width: must be finite and > 0, got -3");
  EXPECT_EQ(ValidateGripper({NAN, 0.7}).code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(ValidateGripper({1.0, -0.1}).message(),
            "gripper.friction: must be finite and >= 0, got -0.1");
  EXPECT_FALSE(ValidateGripper({1.0, INFINITY}).ok());
}

TEST(GripperTest, DefaultWidthIsAQuarterOfTheDiameter) {
  EXPECT_DOUBLE_EQ(DefaultGripperWidth(8.0), 2.0);
}

}  // namespace
}  // namespace tolgrasp
