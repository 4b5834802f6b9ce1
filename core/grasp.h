// A candidate grasp: a pose of the first jaw relative to the nominal part, swept unchanged
// onto every perturbation (Section III-C and MECHANICS.md section 2-3).
//
// The jaw is the segment { p_P + u * d_P : u in [0, w] } with d_P = side * LeftPerp(a_P),
// moved along +a_P from infinity until first contact. On the nominal part its corner p_P is
// what touches the boundary.
#pragma once

#include "core/vec2.h"

namespace tolgrasp {

struct Grasp {
  Vec2 p_P;               // nominal contact point on S_0's boundary, part frame
  Vec2 a_P;               // unit approach direction (the jaw moves along +a_P into the part)
  double phi = 0;         // approach angle, radians, positive clockwise from the inward normal
  int side = +1;          // +1: jaw extends to the left of the approach line (looking along
                          // a_P), -1: to the right
  int edge_filtered = 0;  // edge of S_C the grasp was generated on
  int edge = 0;           // edge of S_0 the contact point lies on

  // Unit direction from the jaw corner on the approach line along the jaw face.
  Vec2 jaw_dir_P() const { return side * LeftPerp(a_P); }
};

}  // namespace tolgrasp
