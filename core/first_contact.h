// f_C (Section III-C, MECHANICS.md section 3): where a grasp's jaw first touches a perturbed
// part when swept along its approach direction from infinity.
//
// Frame: everything is in the perturbed part's frame P. The jaw at travel tau is the segment
//   J(tau) = { p_P + tau * a_P + u * d_P : u in [0, w] },  d_P = grasp.jaw_dir_P(),
// moved from tau = -infinity towards +infinity. The first contact is the smallest tau at which
// J(tau) meets the closed polygon. Writing lat(x) = (x - p_P).d_P and along(x) = (x - p_P).a_P,
// it is min { along(x) : x in polygon, 0 <= lat(x) <= w }, attained on the boundary at either
//   - a vertex with 0 <= lat <= w            (kVertexOnFace; u = lat, so u = 0 or w when a
//                                              vertex meets a jaw corner exactly), or
//   - the crossing of an edge with lat = 0 or lat = w, strictly inside the edge
//                                             (kCornerOnEdge; the jaw corner u = 0 or u = w), or
//   - an edge parallel to the jaw face with positive overlap (kFlush; measure zero on a
//     perturbed part, but every phi = 0 grasp on the nominal outline is flush).
// Every vertex and every edge is examined, so on a non-convex part a far feature (the arm
// tips of a U-channel) that the jaw meets first is found. One O(n) pass, no allocation.
//
// Ties: candidates are compared by `along` exactly; on an exact tie the first found in the
// walk v_0, e_0, v_1, e_1, ... wins (measure zero on perturbed parts). A vertex exactly on a
// jaw corner's line (lat = 0 or w) is reported as kVertexOnFace with u = 0 or w; the push
// (push.h) then pivots on it with the jaw extending to one side only.
#pragma once

#include <cstddef>
#include <span>

#include "core/boundary_boxes.h"
#include "core/grasp.h"
#include "core/vec2.h"

namespace tolgrasp {

// An edge counts as flush with the jaw face when its endpoints' `along` differ by at most
// this times the edge length (the sine of the angle between edge and face). Exact flushness
// only occurs from rounding: a phi = 0 grasp on a nominal edge gives slopes ~1e-16; 1e-9
// absorbs that with seven orders to spare (several operations on coordinates ~1e9 times
// machine epsilon still stay below it) yet is far below any real tilt (a perturbation with
// sigma of 1e-6 of the edge length already tilts it ~1e-6). A near-flush contact classified
// flush differs from its exact treatment only by a rotation below 1e-9 rad.
inline constexpr double kFlushSlopeTol = 1e-9;

struct FirstContact {
  enum class Kind { kNone, kCornerOnEdge, kVertexOnFace, kFlush };
  Kind kind = Kind::kNone;
  // Contacted edge (edge i runs v_i -> v_{i+1 mod n}) for kCornerOnEdge and kFlush; -1 else.
  int edge = -1;
  // Contacted vertex for kVertexOnFace; -1 else.
  int vertex = -1;
  // Contact point, part frame. kFlush: the midpoint of the flush contact section (the
  // overlap of the edge with the jaw face).
  Vec2 q_P = Vec2::Zero();
  // Distance the jaw moved along a_P from p_P to the contact (negative: contact before the
  // jaw corner reaches p_P). Part units.
  double travel = 0;
  // Position of q_P along the jaw face, in [0, w]: 0 or w for kCornerOnEdge (which corner),
  // the vertex's lateral position for kVertexOnFace, the section midpoint for kFlush.
  double u = 0;
  // kFlush only: the flush contact section along the jaw face, [u_lo, u_hi] within [0, w].
  double u_lo = 0;
  double u_hi = 0;
};

// REQUIRES: v_P is a simple CCW polygon with >= 3 vertices; grasp.a_P is unit; width > 0.
// The reference: one O(n) walk.
FirstContact FindFirstContact(std::span<const Vec2> v_P, const Grasp& grasp, double width);

// The same answer, bit for bit, from the boundary boxes of the part (built once per
// perturbation): visits the chunk of the grasp's nominal contact edge (grasp.edge) first, then
// only the chunks whose box meets the jaw's strip and may hold a travel <= the best so far
// (typically O(sqrt n + chunk) work instead of O(n)). Every visited feature goes through the
// walk's own arithmetic; the winner is the smallest (travel, walk position). When rounding
// puts a corner crossing below both of its edge's endpoints -- the one case where the walk's
// skipping of edges could change its answer -- it returns the walk's answer.
FirstContact FindFirstContact(const BoundaryBoxes& boxes, const Grasp& grasp, double width);

// The last step of f_C, shared by both FindFirstContact overloads so that both produce the
// same bits from the same winner: the feature with the smallest travel `best_along` (a vertex
// on the face at lateral position best_u, or edge best_index under the corner best_u = 0 or
// w), its flush check on the adjacent edge(s), and the FirstContact fields.
enum class FirstContactWinner { kVertex, kEdgeCorner };
FirstContact ResolveFirstContact(std::span<const Vec2> v_P, const Grasp& grasp, double width,
                                 FirstContactWinner winner, std::size_t best_index,
                                 double best_u, double best_along);

const char* ToString(FirstContact::Kind kind);

}  // namespace tolgrasp
