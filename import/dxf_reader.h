// The only code that knows the DXF format: reads an ASCII DXF file with Debian's dxflib and
// collects its model-space LINE, ARC, CIRCLE, LWPOLYLINE and 2-D POLYLINE entities (bulges
// included) as drawing segments in the world frame's x, y, plus the layer table and $INSUNITS.
// Everything else is listed as skipped. No geometry beyond the entity -> segment conversion
// (import/outline_import.h does the rest).
#pragma once

#include <string>

#include "core/status.h"
#include "import/drawing.h"

namespace tolgrasp {

// Errors (INVALID_ARGUMENT, "<path>: <problem>, got <value>"): a missing, unreadable or
// binary file, or one without a DXF section structure.
Result<Drawing> ReadDxf(const std::string& path);

// The name of a DXF $INSUNITS code ("mm", "in", ...) in core/length_unit.h's spelling, or ""
// when it has none there (0 unitless, miles, angstroms, ...).
std::string InsunitsName(int insunits);

}  // namespace tolgrasp
