// Checks shared by the studies' option lists (sweep's parameter lists, tradeoff's M_1 and R).
#pragma once

#include <string>
#include <vector>

#include "core/format.h"
#include "core/status.h"

namespace tolgrasp::analysis {

// INVALID_ARGUMENT "<field>: repeats a value, got <v> twice" for the first repeated value; a
// repeat would run the same plan twice and draw it twice.
template <typename T>
Status CheckNoRepeats(const std::string& field, const std::vector<T>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (values[i] == values[j]) {
        return Status::InvalidArgument(field + ": repeats a value, got " +
                                       FormatDouble(static_cast<double>(values[i])) + " twice");
      }
    }
  }
  return Status::Ok();
}

}  // namespace tolgrasp::analysis
