// Parallel-jaw gripper: two thin parallel jaws of equal width.
#pragma once

#include <cstdint>

#include "core/status.h"

namespace tolgrasp {

// Which reading of the mechanics f_gamma applies where the conservative model and the paper's
// rules as written differ (docs/model.md, "The two models"). Both share every other rule.
//   kDefault: the conservative model (Q a lower bound wherever the paper's rule can be
//     optimistic): no slip closure -- a steep corner under jaw 2 tips the part instead of
//     sliding it into closure (MECHANICS.md section 5 item 3, force balance while sliding;
//     issue 7's MuJoCo sweep found no angle limit that separates held from not held); rule 1
//     with a friction margin (|dh| <= (1 - kFrictionMargin) mu |ds|, core/closure.h); a
//     slipping push may slide kSlideOvershoot of mu r into the sticking band (core/push.h),
//     its rotation sense checked where it may stop; rules 2c/2d on tilted sticking corners.
//   kPaper: the paper's Section IV-A3 as written: slip closure by translation along the jaws,
//     with no limit on the slid edge's angle.
enum class MechanicsModel : std::uint8_t { kDefault, kPaper };
const char* ToString(MechanicsModel model);  // "default" / "paper"

struct Gripper {
  double width = 0;  // jaw width w, part units, > 0
  double mu = 0.7;   // Coulomb friction coefficient at both jaws, >= 0; cone half-angle atan(mu)
  MechanicsModel model = MechanicsModel::kDefault;  // rules f_gamma applies (see above)
};

// Default jaw width: 25% of the part's maximum vertex-to-vertex diameter (Section V).
inline double DefaultGripperWidth(double diameter) { return 0.25 * diameter; }

// Errors name "gripper.width" / "gripper.friction" and the value.
Status ValidateGripper(const Gripper& gripper);

}  // namespace tolgrasp
