// The hand-off from the push (f_alpha) to closure (f_beta): where jaw 1 ends up after a
// successful push, as a line of the perturbed part and a range of placements along it.
//
// Frame: the perturbed part's frame P. The jaw line is { o_P + s * u_P }. The part lies to the
// LEFT of u_P, so the squeeze direction of jaw 1 (into the part) is n_P = LeftPerp(u_P). Jaw 1
// covers the segment s in [t, t + w] of the line for one placement t; a zero-slip push gives
// t_lo == t_hi (paper model; the default model's sticking corner that ends flush may slide
// kStickSlide r theta, core/push.h), a conservative-slip push the whole range of positions it
// could end in.
// Jaw 1 touches the part on the contact section s in [contact_lo, contact_hi] intersected with
// [t, t + w] (the flush part of an edge, or the segment between two supporting vertices).
#pragma once

#include "core/vec2.h"

namespace tolgrasp {

struct AlignedJaw {
  Vec2 o_P = Vec2::Zero();  // origin of the line coordinate s
  Vec2 u_P = Vec2::UnitX(); // unit direction of the line; part on its left
  double contact_lo = 0;    // jaw 1's support on the part, in s (part units)
  double contact_hi = 0;
  double t_lo = 0;          // placements: jaw 1 covers [t, t + w] for every t in [t_lo, t_hi]
  double t_hi = 0;
  // Edge of the perturbed polygon jaw 1 lies flush on, with o_P = v_edge and
  // u_P = unit(v_edge+1 - v_edge); -1 when it rests on two vertices that are not one edge.
  // Closure results are cached per (perturbation, edge) for edge >= 0.
  int edge = -1;
  bool slip = false;        // true when reached through a conservative-slip push
};

}  // namespace tolgrasp
