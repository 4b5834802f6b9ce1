// A .dxf PART: import/ (dxflib reader + outline geometry) -> a v1::Part, for `tolgrasp import`
// and for every command whose PART may be a drawing (client/plan_options.cc reads a path
// ending in .dxf through here). Throws UsageError (exit 2) naming the file, flag or entity.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "proto/convert.h"

namespace tolgrasp::cli {

struct DxfFlags {
  std::string layer;                      // --layer L (empty: every layer)
  std::optional<double> chord_tolerance;  // --chord-tolerance T, part units
  std::optional<double> join_tolerance;   // --join-tolerance J, part units
  std::string unit;                       // --unit U: the part's unit (and the drawing's if
                                          // it declares none)
  bool any() const {
    return !layer.empty() || chord_tolerance || join_tolerance || !unit.empty();
  }
};

// Registers --layer, --chord-tolerance, --join-tolerance and --unit on `command`.
void AddDxfFlags(CLI::App* command, DxfFlags* flags);

struct DxfPart {
  v1::Part part;                   // name = `name` or the file's stem, unit, CCW vertices
  std::vector<std::string> notes;  // what the import did: outer loop, holes, skipped, units
};

// True when `path` ends in .dxf (any case).
bool IsDxfPath(const std::string& path);

DxfPart ImportDxfPart(const std::string& path, const DxfFlags& flags, const std::string& name = "");

}  // namespace tolgrasp::cli
