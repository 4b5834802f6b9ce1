// Parallel-jaw gripper: two thin parallel jaws of equal width.
#pragma once

#include "core/status.h"

namespace tolgrasp {

struct Gripper {
  double width = 0;  // jaw width w, part units, > 0
  double mu = 0.7;   // Coulomb friction coefficient at both jaws, >= 0; cone half-angle atan(mu)
};

// Default jaw width: 25% of the part's maximum vertex-to-vertex diameter (Section V).
inline double DefaultGripperWidth(double diameter) { return 0.25 * diameter; }

// Errors name "gripper.width" / "gripper.friction" and the value.
Status ValidateGripper(const Gripper& gripper);

}  // namespace tolgrasp
