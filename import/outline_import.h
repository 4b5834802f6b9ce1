// A drawing's segments -> one part outline: select the layer, scale to part units, join the
// segments into closed loops, discretise arcs within the chord tolerance, refuse
// self-intersecting loops, take the largest loop by area as the outer boundary, and report the
// loops inside it (holes: an outside jaw cannot touch them) while refusing loops outside it.
// Pure; every error is one line "<file>: <what>, got <value>".
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"
#include "core/vec2.h"
#include "import/drawing.h"

namespace tolgrasp {

// Default chord tolerance: this times the bounding-box diagonal of the selected geometry
// (0.01 mm on a 100 mm part). It is a fifth of the sigma of the finest ISO 2768 class (f,
// +-0.15 mm = 3 sigma for 30-120 mm) and at the positioning accuracy of laser and water-jet
// cutters, while a full circle stays at ~160 vertices (pi / sqrt(2 T / r) for T << r) and a
// 90 degree fillet of a tenth of the part's size at ~9.
inline constexpr double kDefaultRelativeChordTolerance = 1e-4;
// Default join tolerance: ends closer than this times the diagonal are one point (1 um on a
// 100 mm part): far above the printing precision of CAD exports (6 or more decimals) and far
// below any feature; an order below the default chord tolerance.
inline constexpr double kDefaultRelativeJoinTolerance = 1e-5;

struct OutlineImportOptions {
  std::string layer;                      // empty: every layer
  std::optional<double> chord_tolerance;  // part units, > 0; default relative (above)
  std::optional<double> join_tolerance;   // part units, >= 0; default relative (above)
  double scale = 1.0;                     // part units per drawing unit, > 0
  std::size_t max_vertices = 4096;        // of the outer boundary (the part-file limit)
};

struct ImportedLoop {
  std::vector<Vec2> vertices;  // counter-clockwise, part units, no closing duplicate
  double area = 0;             // > 0, squared part units (of the chord polygon)
  std::string source;          // its first segment's entity ("LWPOLYLINE #2 (handle 31)"),
                               // without a polyline's " segment j"
  std::size_t segments = 0;    // drawing segments it was made of
  std::size_t arcs = 0;        // of which arcs
};

struct ImportedOutline {
  ImportedLoop outer;               // the part's outline
  std::vector<ImportedLoop> holes;  // loops inside it (ignored by the planner)
  double chord_tolerance = 0;       // used, part units
  double join_tolerance = 0;        // used, part units
  double size = 0;                  // bounding-box diagonal of the selected geometry, part units
};

// `file` prefixes every error message. Errors: unknown or empty layer, open chains, branching
// ends, self-intersecting loops, loops outside the largest (several parts) or crossing it, an
// outer boundary over the vertex limit (RESOURCE_EXHAUSTED), bad tolerances.
Result<ImportedOutline> ImportOutline(const Drawing& drawing, const OutlineImportOptions& options,
                                      std::string_view file);

}  // namespace tolgrasp
