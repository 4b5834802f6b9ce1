// `tolgrasp sweep`: sensitivity of the plan to its parameters and to the tolerance (Section
// V-C, Table I). The cross product of d_C (filter), rho (density), |Phi| (angles) and a scale
// on every tolerance sigma, one plan each, submitted as one batch. Row i is exactly
// `tolgrasp plan` of the base job with --filter, --density, --angles and --sigma-scale set to
// its values (explicit candidate angles in the base job are dropped when --angles is swept).
#pragma once

#include <optional>
#include <vector>

#include "analysis/job_runner.h"

namespace tolgrasp::analysis {

// An empty list sweeps nothing in that dimension: every row keeps the base job's own value
// (its filter, density, angle count or explicit angles, tolerance scale), so a sweep with no
// lists at all is one row equal to `plan` of the base job.
struct SweepOptions {
  std::vector<double> filters;
  std::vector<double> densities;
  std::vector<std::uint32_t> angles;
  std::vector<double> sigma_scales;
  BatchProgress progress;
};

// Rows per sweep: each is a whole plan.
inline constexpr std::size_t kMaxSweepRows = 10000;

// The job of one row; an absent value keeps the base job's.
v1::JobSpec SweepJob(const v1::JobSpec& base, std::optional<double> filter,
                     std::optional<double> density, std::optional<std::uint32_t> angles,
                     std::optional<double> sigma_scale);

// Errors: "filter" / "density" / "angles" / "sigma_scale" when a list repeats a value, a row's
// job error (field-named, prefixed with the row), RESOURCE_EXHAUSTED "sweep" above
// kMaxSweepRows rows, or the runner's.
Result<v1::SweepResult> RunSweep(const v1::JobSpec& base, const SweepOptions& options,
                                 JobRunner& runner);

}  // namespace tolgrasp::analysis
