// The whisker diagram of a plan result (the paper's Figs. 1, 8, 9) drawn with cairo: the
// nominal part outline, its centre of mass C, one segment per candidate from its contact point
// outward along its approach line (length proportional to Q, the longest ~ 0.25 of the part
// diameter), g* labelled and drawn with both jaws, and optionally sampled perturbations in
// light grey underneath. Written as SVG and/or PNG.
#pragma once

#include <string>

#include "proto/convert.h"

namespace tolgrasp::cli {

struct RenderOptions {
  int size_px = 900;       // width of the picture; height follows the part's aspect ratio
  int perturbations = 0;   // K sampled perturbations drawn underneath (0: none)
  bool tolerance = false;  // 2-sigma ellipses of every vertex and of C (the paper's Fig. 11)
};

// Either path may be empty. Throws UsageError if the result's job no longer resolves (e.g. a
// hand-edited file) and RuntimeFailure naming the path if a file cannot be written.
void RenderWhiskerDiagram(const v1::PlanResult& result, const RenderOptions& options,
                          const std::string& svg_path, const std::string& png_path);

}  // namespace tolgrasp::cli
