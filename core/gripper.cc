#include "core/gripper.h"

#include <cmath>

#include "core/format.h"

namespace tolgrasp {

Status ValidateGripper(const Gripper& gripper) {
  if (!std::isfinite(gripper.width) || !(gripper.width > 0)) {
    return Status::InvalidArgument("gripper.width: must be finite and > 0, got " +
                                   FormatDouble(gripper.width));
  }
  if (!std::isfinite(gripper.mu) || !(gripper.mu >= 0)) {
    return Status::InvalidArgument("gripper.friction: must be finite and >= 0, got " +
                                   FormatDouble(gripper.mu));
  }
  return Status::Ok();
}

}  // namespace tolgrasp
