// Point-in-polygon for closed loops of any orientation, exact in the orientation predicate
// (core/polygon.h's Orientation), so a point on an edge is reported as on it. Pure.
#pragma once

#include <span>

#include "core/vec2.h"

namespace tolgrasp {

enum class Containment { kOutside, kBoundary, kInside };

// Where p lies relative to the closed polygon v_0 .. v_{n-1} (n >= 3, simple): crossing number
// with the half-open rule on y, boundary tested exactly first.
Containment Locate(std::span<const Vec2> polygon, const Vec2& p);

}  // namespace tolgrasp
