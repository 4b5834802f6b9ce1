#include "client/dxf_part.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "client/commands.h"
#include "core/format.h"
#include "core/length_unit.h"
#include "core/part.h"
#include "import/dxf_reader.h"
#include "import/outline_import.h"

namespace tolgrasp::cli {
namespace {

std::string Plural(std::size_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

std::string DescribeLoop(const ImportedLoop& loop) {
  return "the loop of " + loop.source + ", " + Plural(loop.segments, "segment") + " (" +
         Plural(loop.arcs, "arc") + ") -> " + std::to_string(loop.vertices.size()) + " vertices" +
         ", area " + FormatDouble(loop.area);
}

}  // namespace

void AddDxfFlags(CLI::App* command, DxfFlags* flags) {
  command->add_option("--layer", flags->layer,
                      "DXF PART: import only this layer (default: every layer)");
  command->add_option("--chord-tolerance", flags->chord_tolerance,
                      "DXF PART: largest distance between an arc and its chords, part units "
                      "(default 1e-4 of the drawing's diagonal)");
  command->add_option("--join-tolerance", flags->join_tolerance,
                      "DXF PART: segment ends closer than this are joined, part units "
                      "(default 1e-5 of the drawing's diagonal)");
  command->add_option("--unit", flags->unit,
                      "DXF PART: the part's unit (" + KnownLengthUnits() +
                          "); converts from the drawing's $INSUNITS, or names it when the "
                          "drawing declares none");
}

bool IsDxfPath(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".dxf";
}

DxfPart ImportDxfPart(const std::string& path, const DxfFlags& flags, const std::string& name) {
  Result<Drawing> drawing = ReadDxf(path);
  if (!drawing.ok()) throw UsageError(drawing.status().message());
  DxfPart out;

  // Units: the drawing's $INSUNITS, converted to --unit when both are known.
  const std::string drawing_unit = InsunitsName(drawing->insunits);
  OutlineImportOptions options;
  options.layer = flags.layer;
  options.chord_tolerance = flags.chord_tolerance;
  options.join_tolerance = flags.join_tolerance;
  std::string unit = drawing_unit;
  if (!flags.unit.empty()) {
    const std::optional<double> to = MillimetresPerUnit(flags.unit);
    if (!to) {
      throw UsageError("--unit: must be one of " + KnownLengthUnits() + ", got " + flags.unit);
    }
    if (drawing->insunits != 0) {
      if (drawing_unit.empty()) {
        throw UsageError(path + ": $INSUNITS is a unit tolgrasp cannot convert to --unit " +
                         flags.unit + " (it converts " + KnownLengthUnits() + "), got " +
                         std::to_string(drawing->insunits));
      }
      options.scale = *MillimetresPerUnit(drawing_unit) / *to;
      if (options.scale != 1.0) {
        out.notes.push_back(path + ": drawing in " + drawing_unit + " ($INSUNITS " +
                            std::to_string(drawing->insunits) + "), converted to " + flags.unit +
                            " (x " + FormatDouble(options.scale) + ")");
      }
    } else {
      out.notes.push_back(path + ": the drawing declares no unit ($INSUNITS 0); read as " +
                          flags.unit);
    }
    unit = flags.unit;
  } else if (drawing_unit.empty()) {
    out.notes.push_back(path + ": the drawing declares no unit " +
                        (drawing->insunits == 0
                             ? std::string("($INSUNITS 0)")
                             : "tolgrasp knows ($INSUNITS " + std::to_string(drawing->insunits) +
                                   ")") +
                        "; give --unit to name it (ISO 2768 tolerances need it)");
  }

  Result<ImportedOutline> outline = ImportOutline(*drawing, options, path);
  if (!outline.ok()) throw UsageError(outline.status().message());

  out.part.set_name(!name.empty() ? name : std::filesystem::path(path).stem().string());
  out.part.set_unit(unit);
  for (const Vec2& p : outline->outer.vertices) {
    v1::Point2* q = out.part.add_vertices();
    q->set_x(p.x());
    q->set_y(p.y());
  }
  std::string description = "Imported from " + std::filesystem::path(path).filename().string() +
                            (flags.layer.empty() ? "" : " (layer " + flags.layer + ")") + ": " +
                            DescribeLoop(outline->outer) + ", chord tolerance " +
                            FormatDouble(outline->chord_tolerance);
  if (!outline->holes.empty()) {
    description += "; " + Plural(outline->holes.size(), "hole") + " ignored";
  }
  out.part.set_description(description);

  out.notes.push_back(path + ": outer boundary: " + DescribeLoop(outline->outer) +
                      " (chord tolerance " + FormatDouble(outline->chord_tolerance) +
                      ", join tolerance " + FormatDouble(outline->join_tolerance) + ")");
  for (const ImportedLoop& hole : outline->holes) {
    out.notes.push_back(path + ": hole ignored (an outside jaw cannot touch it): " +
                        DescribeLoop(hole));
  }
  std::size_t skipped = 0;
  std::string skipped_types;
  for (const SkippedEntity& e : drawing->skipped) {
    if (!flags.layer.empty() && e.layer != flags.layer) continue;
    ++skipped;
    if (skipped_types.find(e.type) == std::string::npos) {
      skipped_types += (skipped_types.empty() ? "" : ", ") + e.type + " (" + e.reason + ")";
    }
  }
  if (skipped > 0) {
    out.notes.push_back(path + ": " + Plural(skipped, "entity") + " not imported: " +
                        skipped_types);
  }

  // The outline must make a valid part (coordinate limits, collinear merge, simplicity).
  std::vector<Vec2> vertices(outline->outer.vertices);
  Result<Part> part = MakePart(out.part.name(), std::move(vertices), std::nullopt);
  if (!part.ok()) {
    throw UsageError(path + ": the imported outline is not a valid part: " +
                     part.status().message());
  }
  return out;
}

}  // namespace tolgrasp::cli
