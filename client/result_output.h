// Writing a PlanResult for people and programs: the console table, the result JSON file, the
// per-candidate CSV file and the whisker-diagram SVG. Shared by `plan` (local) and
// `result`/`submit` (cluster), so both print and write the same things.
#pragma once

#include <cstddef>
#include <functional>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>

#include "proto/convert.h"

namespace tolgrasp::cli {

struct OutputFlags {
  std::string out_path;   // --out RESULT.json or RESULT.pb
  std::string csv_path;   // --csv FILE
  std::string svg_path;   // --svg FILE (whisker diagram of the result)
  std::string trace_path; // --trace FILE (convergence trace CSV; plan/submit also record it)
  std::size_t top = 10;   // --top N rows in the table
  bool quiet = false;     // --quiet: no progress, no table
};

// Registers --out, --csv, --svg, --trace, --top and --quiet on `command`.
void AddOutputFlags(CLI::App* command, OutputFlags* flags);

// The table of the `top` best candidates (rank, index, contact x y, angle, side, edge, Q,
// q_lower, successes/trials) followed by g*, Q*, evaluations, rejected, eta_hat, rounds,
// wall time and evaluations per second.
void PrintResultTable(std::ostream& out, const v1::PlanResult& result, std::size_t top);

// One header line, then one row per candidate in index order. Columns (docs/formats.md):
// index,rank,contact_x,contact_y,approach_x,approach_y,angle_deg,side,edge,edge_filtered,
// q,q_lower,successes,trials,eliminated_round
void WriteCandidatesCsv(std::ostream& out, const v1::PlanResult& result);

// Writes every file named in `flags` (result JSON, CSV, SVG, trace CSV). Throws UsageError
// naming the path if it cannot be created (bad directory, permissions) or, for --trace, if the
// result has no trace; RuntimeFailure if writing fails.
void WriteResultFiles(const OutputFlags& flags, const v1::PlanResult& result);

// Writes `text` to `path` (to path.tmp, then renamed, so readers never see half a file).
// Throws as WriteResultFiles does.
void WriteTextFile(const std::string& path, const std::string& text);
// The same for output streamed by `write` (which may set the stream's error state).
void WriteFileAtomically(const std::string& path,
                         const std::function<void(std::ostream&)>& write);
// --out: the binary PlanResult if `path` ends in .pb, else JSON streamed by WriteResultJson
// (proto/result_json.h). Throws as WriteResultFiles does.
void WriteResultFile(const std::string& path, const v1::PlanResult& result);

// Reads a result file written by --out (JSON, or binary if the name ends in .pb). Throws
// UsageError naming the path on any problem.
v1::PlanResult ReadResultFile(const std::string& path);

}  // namespace tolgrasp::cli
