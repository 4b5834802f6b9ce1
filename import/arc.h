// Circular arcs of a drawing: from a DXF bulge, their extent, and their discretisation into
// chords within a chord tolerance (the largest sagitta, i.e. the largest distance between the
// arc and its chord polygon). Pure geometry, drawing frame; angles in radians.
#pragma once

#include <cstddef>
#include <vector>

#include "core/status.h"
#include "core/vec2.h"

namespace tolgrasp {

inline constexpr double kFullTurn = 6.283185307179586;  // 2 pi

// The arc { center + radius (cos t, sin t) : t from `start` to `start + sweep` }; sweep > 0
// runs counter-clockwise. Invariant (by the makers below): radius > 0, 0 < |sweep| <= 2 pi.
struct Arc {
  Vec2 center;
  double radius = 0;
  double start = 0;
  double sweep = 0;

  Vec2 PointAt(double angle) const;  // center + radius (cos angle, sin angle)
  Vec2 Start() const { return PointAt(start); }
  Vec2 End() const { return PointAt(start + sweep); }
  bool IsFullCircle() const;         // |sweep| == 2 pi
};

// The arc of a polyline segment a -> b with DXF bulge `bulge` = tan(sweep / 4) (> 0:
// counter-clockwise, 1: a half circle, > 1: more than half). REQUIRES: a != b, bulge finite and
// != 0. Centre = midpoint + LeftPerp(b - a) (1 - bulge^2) / (4 bulge); radius = |b - a|
// (1 + bulge^2) / (4 |bulge|).
Arc ArcFromBulge(const Vec2& a, const Vec2& b, double bulge);

// The arc of a DXF ARC: counter-clockwise from `start_deg` to `end_deg` (degrees); equal
// angles are a full circle.
Arc ArcFromDegrees(const Vec2& center, double radius, double start_deg, double end_deg);

// Lower-left and upper-right corners of the arc's bounding box (endpoints and the axis
// extremes the arc passes).
void ArcBounds(const Arc& arc, Vec2* lo, Vec2* hi);

// No chord of a discretised arc spans more than this (120 degrees): a full circle has at least
// 3 chords, a half circle 2, so a loop made of arcs alone is still a polygon.
inline constexpr double kMaxChordAngle = kFullTurn / 3.0;
// More chords than this on one arc means a chord tolerance far below the drawing's precision.
inline constexpr std::size_t kMaxChordsPerArc = 1'000'000;

// The fewest equal chords whose sagitta radius (1 - cos(angle / 2)) is <= chord_tolerance,
// and at most kMaxChordAngle each. Error (INVALID_ARGUMENT, naming the tolerance) above
// kMaxChordsPerArc. REQUIRES: chord_tolerance > 0.
Result<std::size_t> ArcChordCount(const Arc& arc, double chord_tolerance);

// The interior points of the arc's chord polygon with `chords` equal chords, from its start
// to its end (chords - 1 points, all exactly on the circle up to rounding; the endpoints are
// the caller's, so adjacent segments share them).
std::vector<Vec2> ArcInteriorPoints(const Arc& arc, std::size_t chords);

}  // namespace tolgrasp
