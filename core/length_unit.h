// Length units by name, for the part file's `unit` label where a conversion needs it (ISO 2768
// tables are in millimetres; DXF drawings declare $INSUNITS). Pure lookup, no I/O.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace tolgrasp {

// Millimetres per one `unit`: "mm", "cm", "dm", "m", "um" (or "µm"), "in" (or "inch"), "ft",
// "mil" (or "thou"); case-sensitive, as drawings write them. nullopt for anything else
// ("px", "", ...): such a part has no known length unit.
std::optional<double> MillimetresPerUnit(std::string_view unit);

// The names MillimetresPerUnit accepts, for error messages: "mm, cm, dm, m, um, in, ft, mil".
std::string KnownLengthUnits();

}  // namespace tolgrasp
