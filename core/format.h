// Number formatting for error messages: the shortest text that reads back to the same double
// (std::to_chars), so a message quotes exactly the value the caller passed.
#pragma once

#include <charconv>
#include <string>

#include "core/vec2.h"

namespace tolgrasp {

inline std::string FormatDouble(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// "(x, y)"
// (Built by append: GCC 12 at -O3 reports a false -Wrestrict on "(" + std::string.)
inline std::string FormatPoint(const Vec2& p) {
  std::string s(1, '(');
  s.append(FormatDouble(p.x())).append(", ").append(FormatDouble(p.y())).append(1, ')');
  return s;
}

}  // namespace tolgrasp
