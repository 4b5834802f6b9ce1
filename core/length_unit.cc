#include "core/length_unit.h"

#include <array>
#include <utility>

namespace tolgrasp {
namespace {

struct UnitName {
  std::string_view name;
  double millimetres;
  bool listed;  // shown by KnownLengthUnits (aliases are not)
};

// Exact by definition: 1 in = 25.4 mm (1959 international yard and pound), 1 ft = 12 in,
// 1 mil = 1/1000 in.
constexpr std::array<UnitName, 11> kUnits = {{
    {"mm", 1.0, true},
    {"cm", 10.0, true},
    {"dm", 100.0, true},
    {"m", 1000.0, true},
    {"um", 1e-3, true},
    {"\u00b5m", 1e-3, false},
    {"in", 25.4, true},
    {"inch", 25.4, false},
    {"ft", 304.8, true},
    {"mil", 0.0254, true},
    {"thou", 0.0254, false},
}};

}  // namespace

std::optional<double> MillimetresPerUnit(std::string_view unit) {
  for (const UnitName& u : kUnits) {
    if (u.name == unit) return u.millimetres;
  }
  return std::nullopt;
}

std::string KnownLengthUnits() {
  std::string names;
  for (const UnitName& u : kUnits) {
    if (!u.listed) continue;
    if (!names.empty()) names += ", ";
    names += u.name;
  }
  return names;
}

}  // namespace tolgrasp
