// `tolgrasp sweep`: sensitivity of the plan to its parameters and to the tolerance (Section
// V-C, Table I). The cross product of d_C (filter), rho (density), |Phi| (angles) and a scale
// on every tolerance sigma, one plan each, submitted as one batch. Row i is exactly
// `tolgrasp plan` of the base job with --filter, --density, --angles and --sigma-scale set to
// its values (explicit candidate angles in the base job are dropped so --angles applies).
#pragma once

#include <vector>

#include "analysis/job_runner.h"

namespace tolgrasp::analysis {

struct SweepOptions {
  std::vector<double> filters = {0.0};
  std::vector<double> densities = {1.5};
  std::vector<std::uint32_t> angles = {5};
  std::vector<double> sigma_scales = {1.0};
  BatchProgress progress;
};

// The job of one row.
v1::JobSpec SweepJob(const v1::JobSpec& base, double filter, double density,
                     std::uint32_t angles, double sigma_scale);

// Errors: "filter" / "density" / "angles" / "sigma_scale" when a list is empty or repeats a
// value, a row's job error (field-named, prefixed with the row), or the runner's.
Result<v1::SweepResult> RunSweep(const v1::JobSpec& base, const SweepOptions& options,
                                 JobRunner& runner);

}  // namespace tolgrasp::analysis
