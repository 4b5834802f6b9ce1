#include "core/gripper.h"

#include <cmath>

#include "core/format.h"

namespace tolgrasp {

const char* ToString(MechanicsModel model) {
  switch (model) {
    case MechanicsModel::kDefault: return "default";
    case MechanicsModel::kPaper: return "paper";
  }
  return "unknown";
}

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
