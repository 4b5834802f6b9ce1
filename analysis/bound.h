// `tolgrasp bound`: tolerance bounds for a quality threshold (Section V-E, Figs. 11-12). For
// one grasp (given, or g* of the part at its own tolerance) and each tolerance group
// (tolerance_groups.h), the largest isotropic sigma of that group at which the grasp's Q stays
// >= the threshold, the other groups held at the part's own tolerance; for the `all` group also
// the largest sigma at which the re-planned Q* (any grasp) does. Searches run in lockstep, one
// runner batch per step, and finish with a regular grid of Q(sigma) for the Fig. 12 curves.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "analysis/job_runner.h"
#include "analysis/tolerance_groups.h"

namespace tolgrasp::analysis {

struct BoundOptions {
  double quality_threshold = 0.9;         // in (0, 1]
  std::optional<std::uint32_t> grasp;     // candidate index; absent: g* at the own tolerance
  std::vector<ToleranceGroup> groups = {ToleranceGroup::kNearEdge, ToleranceGroup::kOther,
                                        ToleranceGroup::kCom, ToleranceGroup::kAll};
  bool replan = true;                     // the `all` group's replanned_max_sigma
  double sigma_cap = 0;                   // part units; 0: kDefaultSigmaCapFraction * r_max
  double relative_precision = 0.01;       // in (0, 1)
  std::uint32_t grid_points = 8;          // >= 2: grid sigmas k * top / grid_points, k = 0..
  std::function<void(const std::string&)> progress;  // one line per batch
};

// At sigma = r_max / 2 every sample is a scribble; a bound above it means "any tolerance".
inline constexpr double kDefaultSigmaCapFraction = 0.5;

// Errors: the base job's (field-named), "quality" / "grasp" / "sigma_cap" /
// "relative_precision" / "grid_points" / "groups" naming the value, or the runner's.
Result<v1::BoundResult> RunBound(const v1::JobSpec& base, const BoundOptions& options,
                                 JobRunner& runner);

// A one-sided upper Clopper-Pearson bound: 1 - lower(trials - successes, trials).
double ClopperPearsonUpper(std::uint64_t successes, std::uint64_t trials, double confidence);

// The base job made non-adaptive and single-grasp: `grasp` evaluated on the perturbations
// [0, N) of `base` (N = its total), tolerance `tolerance`, no convergence stop.
v1::JobSpec SingleGraspJob(const ResolvedJob& base, const v1::GraspPose& grasp,
                           const v1::Tolerance& tolerance);

}  // namespace tolgrasp::analysis
