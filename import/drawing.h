// A 2-D drawing as the import reads it: straight and circular segments with the layer and the
// entity they came from, in the drawing frame (the DXF world frame's x, y) and drawing units.
// The plain data between a file reader (import/dxf_reader.h, the only code that knows DXF)
// and the pure geometry that turns it into an outline (import/outline_import.h).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "import/arc.h"
#include "core/vec2.h"

namespace tolgrasp {

// One piece of boundary from `a` to `b`. A full circle has a == b and |arc->sweep| = 2 pi.
struct DrawingSegment {
  Vec2 a;                  // start
  Vec2 b;                  // end
  std::optional<Arc> arc;  // absent: the straight line a -> b; present: a and b lie on it
  std::string layer;
  std::string source;      // the entity, for messages: "LINE #4 (handle 2F)"
};

// An entity the reader saw but does not import (ELLIPSE, SPLINE, INSERT, ...).
struct SkippedEntity {
  std::string type;
  std::string layer;
  std::string reason;      // "not supported", "in a block", "tilted extrusion", ...
};

struct Drawing {
  std::vector<DrawingSegment> segments;  // model space, file order
  std::vector<std::string> layers;       // the LAYER table, file order
  int insunits = 0;                      // DXF $INSUNITS (0: unitless or absent)
  std::vector<SkippedEntity> skipped;
};

}  // namespace tolgrasp
