// Closed loops from a bag of drawing segments joined end to end: the graph of segment ends
// (ends within the join tolerance are one node) must have exactly two ends at every node.
// Pure; drawing frame and units.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "core/status.h"
#include "core/vec2.h"
#include "import/drawing.h"

namespace tolgrasp {

// Segment `segment` of the input traversed from `from` to `to` (its own a -> b, or b -> a when
// `reversed`); `from` and `to` are the joined nodes' positions (the first end in input order
// of each node), so consecutive edges of a loop share their point exactly.
struct LoopEdge {
  std::size_t segment = 0;
  bool reversed = false;
  Vec2 from;
  Vec2 to;
};

// Edges in order; the last edge's `to` is the first edge's `from`.
using Loop = std::vector<LoopEdge>;

// Segments no longer than the join tolerance (chord <= tolerance, not a full circle) are
// dropped and their two ends joined. Loops come in the order of their lowest segment; each
// starts at its lowest segment, in that segment's own direction.
// Errors (INVALID_ARGUMENT, naming segment sources and points):
//   "open outline: <source> ends at (x, y) with no other segment end within <tol> ..."
//   "outline branches: <k> segment ends meet at (x, y): <sources>"
// REQUIRES: join_tolerance >= 0.
Result<std::vector<Loop>> AssembleLoops(std::span<const DrawingSegment> segments,
                                        double join_tolerance);

// True when the segment is dropped by AssembleLoops (shorter than the join tolerance).
bool IsDegenerateSegment(const DrawingSegment& segment, double join_tolerance);

}  // namespace tolgrasp
