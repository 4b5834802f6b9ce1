// tolgrasp import DRAWING.dxf --out PART.json: a drawing's outer boundary as a part file
// (client/dxf_part.h does the import; this parses flags, applies optional drafted tolerances,
// validates the part as a plan would, and writes it). The report goes to stdout.
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "client/commands.h"
#include "client/dxf_part.h"
#include "client/result_output.h"
#include "core/format.h"
#include "proto/convert.h"

namespace tolgrasp::cli {
namespace {

struct ImportCommand {
  std::string dxf_path;
  std::string out_path;
  std::string name;
  DxfFlags dxf;
  std::string iso2768;
  std::optional<double> profile_tolerance;
  bool quiet = false;
};

void RunImport(const ImportCommand& command) {
  DxfPart imported = ImportDxfPart(command.dxf_path, command.dxf, command.name);
  v1::Tolerance* tolerance = imported.part.mutable_tolerance();
  if (!command.iso2768.empty() && command.profile_tolerance) {
    throw UsageError("--profile-tolerance: cannot be combined with --iso2768, got " +
                     FormatDouble(*command.profile_tolerance));
  }
  if (!command.iso2768.empty()) {
    v1::Tolerance::Iso2768 c = v1::Tolerance::ISO2768_UNSPECIFIED;
    if (command.iso2768 == "f") c = v1::Tolerance::ISO2768_F;
    if (command.iso2768 == "m") c = v1::Tolerance::ISO2768_M;
    if (command.iso2768 == "c") c = v1::Tolerance::ISO2768_C;
    if (command.iso2768 == "v") c = v1::Tolerance::ISO2768_V;
    if (c == v1::Tolerance::ISO2768_UNSPECIFIED) {
      throw UsageError("--iso2768: must be f, m, c or v (ISO 2768-1 class), got " +
                       command.iso2768);
    }
    tolerance->set_iso2768(c);
  }
  if (command.profile_tolerance) tolerance->set_profile_tolerance(*command.profile_tolerance);
  if (tolerance->ByteSizeLong() == 0) imported.part.clear_tolerance();
  // Validate as a plan would, so the file written is one that plans.
  v1::JobSpec spec;
  *spec.mutable_part() = imported.part;
  Result<ResolvedJob> job = ResolveJob(spec);
  if (!job.ok()) throw UsageError(job.status().message());
  WriteTextFile(command.out_path, ToJson(imported.part));
  if (!command.quiet) {
    for (const std::string& note : imported.notes) std::cout << note << "\n";
    std::cout << "wrote " << command.out_path << ": " << imported.part.vertices_size()
              << " vertices (" << job->model.part.outline.size()
              << " after merging collinear ones)" << (imported.part.unit().empty() ? "" : ", unit ")
              << imported.part.unit() << "\n";
  }
}

}  // namespace

void AddImportCommand(CLI::App& app) {
  auto command = std::make_shared<ImportCommand>();
  CLI::App* sub = app.add_subcommand(
      "import",
      "Import a part outline from a DXF drawing: the largest closed loop of LINE, ARC, CIRCLE "
      "and (LW)POLYLINE entities, arcs as chords; inner loops (holes) are reported and ignored");
  sub->add_option("drawing", command->dxf_path, "ASCII DXF file")->required();
  sub->add_option("--out,-o", command->out_path, "Part file to write (JSON)")->required();
  sub->add_option("--name", command->name, "Part name (default: the file's stem)");
  AddDxfFlags(sub, &command->dxf);
  sub->add_option("--iso2768", command->iso2768,
                  "Write an ISO 2768-1 general tolerance class (f, m, c, v) into the part");
  sub->add_option("--profile-tolerance", command->profile_tolerance,
                  "Write a profile tolerance zone width T (part units) into the part");
  sub->add_flag("--quiet,-q", command->quiet, "No report");
  sub->callback([command] { RunImport(*command); });
}

}  // namespace tolgrasp::cli
