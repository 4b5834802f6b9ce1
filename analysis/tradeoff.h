// `tolgrasp tradeoff`: evaluations vs quality of the adaptive schedule (Section V-F, Figs.
// 14-15). For every (M_1, R) the two-round schedule [M_1, N - M_1] with keep fraction R is run
// on each seed, and so is the full non-adaptive plan on N perturbations; per seed
//   eta_hat = the adaptive plan's evaluations / (N |G_1|)
//   Q_hat*  = full-run Q of the grasp the schedule picks / full-run Q*  (1 when Q* = 0)
// and per cell their mean (the expected value over seeds) and minimum (the worst). Both runs
// of a seed sample the same perturbations, so the full run's Q of the picked grasp is its Q on
// exactly the data the schedule saw plus the rest. The adaptive runs carry no confirmation
// set: the trade-off is about what the schedule selects, measured on the full run.
#pragma once

#include <vector>

#include "analysis/job_runner.h"

namespace tolgrasp::analysis {

struct TradeoffOptions {
  std::vector<std::uint64_t> first_rounds = {1, 2, 5, 10, 20};        // M_1, each in [1, N)
  std::vector<double> keep_fractions = {0.0015, 0.01, 0.05, 0.1, 0.2};  // R, each in (0, 1]
  std::uint32_t seeds = 3;  // seeds base.seed, base.seed + 1, ...
  BatchProgress progress;
};

// The adaptive job of one (M_1, R, seed), and the full run of a seed.
v1::JobSpec TradeoffJob(const ResolvedJob& base, std::uint64_t first_round, double keep_fraction,
                        std::uint64_t seed);
v1::JobSpec FullRunJob(const ResolvedJob& base, std::uint64_t seed);

// Errors: "first_round" / "keep_fraction" / "seeds" naming the value, the base job's, or the
// runner's.
Result<v1::TradeoffResult> RunTradeoff(const v1::JobSpec& base, const TradeoffOptions& options,
                                       JobRunner& runner);

}  // namespace tolgrasp::analysis
