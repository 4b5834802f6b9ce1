// A part: outline polygon S_0 plus nominal centre of mass C, both in part frame P.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/polygon.h"
#include "core/status.h"
#include "core/vec2.h"

namespace tolgrasp {

struct Part {
  std::string name;
  Polygon outline;           // S_0, validated (see polygon.h for its invariants)
  Vec2 p_PC;                 // nominal centre of mass; inside the convex hull of `outline`
  std::vector<int> input_index;  // outline vertex i came from part-file vertex input_index[i]
  // The part file's last vertex closed the outline on its first (ClosesOnItself) and was
  // dropped; input_index then never names it.
  bool closing_duplicate_dropped = false;
};

// Validates a part. A closing duplicate (the last vertex repeating the first within
// kClosingDuplicateTolerance, see polygon.h) is dropped first; every other repeated vertex is
// an error. `com` absent means the area centroid. The centre of mass must lie inside
// the outline's convex hull (not necessarily inside the outline: a U-channel's does not).
// Errors name "part.vertices[i]" or "part.center_of_mass" and the value.
Result<Part> MakePart(std::string name, std::vector<Vec2> vertices, std::optional<Vec2> com,
                      const PolygonLimits& limits = {});

}  // namespace tolgrasp
