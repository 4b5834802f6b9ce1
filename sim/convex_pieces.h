// Convex decomposition of a simple polygon, for the physics-engine model of an extruded part
// (sim/push_grasp_sim.h): MuJoCo collides convex geoms only, so a non-convex outline becomes a
// union of convex prisms.
//
// Method: ear-clipping triangulation (O(n^3) worst case, fine for outlines of <= a few hundred
// vertices), then Hertel-Mehlhorn merging: a diagonal shared by two pieces is removed whenever
// the union is still convex, so the result has at most 4x the minimum number of pieces and no
// sliver triangles on convex stretches. A convex input comes back as one piece, unchanged.
// Every piece is CCW, strictly convex or with collinear points only where the input had them,
// and the pieces tile the polygon exactly (their areas sum to its area; tested).
#pragma once

#include <span>
#include <vector>

#include "core/vec2.h"

namespace tolgrasp::sim {

// REQUIRES: v is a simple CCW polygon with >= 3 vertices. Pieces are lists of the polygon's
// own vertices (copied), CCW.
std::vector<std::vector<Vec2>> ConvexPieces(std::span<const Vec2> v);

// True when every turn of the CCW polygon v is left or straight (cross >= -tol * scale^2).
bool IsConvexCcw(std::span<const Vec2> v);

}  // namespace tolgrasp::sim
