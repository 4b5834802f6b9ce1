// The convergence trace of a plan (the paper's Fig. 10): Q* and its lower bound after every
// block of convergence.check_every perturbations, the points where g* changed, and the point
// after which it never changed again (settled_at). As CSV and as a cairo plot (SVG / PNG).
#pragma once

#include <ostream>
#include <string>

#include "proto/convert.h"

namespace tolgrasp::cli {

// One header line, then one row per trace point. Columns (docs/formats.md):
// perturbations,q_star,q_star_lower,best,active,settled
// (settled = 1 from the first point at which g* reached its final value for good, else 0).
// Throws UsageError if the result has no trace.
void WriteTraceCsv(std::ostream& out, const v1::PlanResult& result);

struct TracePlotOptions {
  int width_px = 900;  // height is 0.62 of it
};

// Either path may be empty. Throws UsageError if the result has no trace or the size is out of
// range, naming it; UsageError naming the path if a file cannot be written.
void RenderTracePlot(const v1::PlanResult& result, const TracePlotOptions& options,
                     const std::string& svg_path, const std::string& png_path);

}  // namespace tolgrasp::cli
