#include "analysis/tradeoff.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "analysis/list_checks.h"
#include "core/format.h"

namespace tolgrasp::analysis {
namespace {

// Seeds per study: each adds a full run and |M_1| x |R| adaptive runs.
constexpr std::uint32_t kMaxSeeds = 1000;
// Plans per study: (|M_1| |R| + 1) seeds.
constexpr std::size_t kMaxTradeoffJobs = 10000;

}  // namespace

v1::JobSpec FullRunJob(const ResolvedJob& base, std::uint64_t seed) {
  v1::JobSpec job = base.spec;
  job.clear_perturbations_per_round();
  job.set_perturbations(base.spec.perturbations());
  job.set_seed(seed);
  job.mutable_convergence()->set_enabled(false);
  job.set_trace(false);
  return job;
}

v1::JobSpec TradeoffJob(const ResolvedJob& base, std::uint64_t first_round, double keep_fraction,
                        std::uint64_t seed) {
  v1::JobSpec job = FullRunJob(base, seed);
  const std::uint64_t n = base.spec.perturbations();
  job.clear_perturbations();
  job.add_perturbations_per_round(static_cast<std::uint32_t>(first_round));
  job.add_perturbations_per_round(static_cast<std::uint32_t>(n - first_round));
  job.set_keep_fraction(keep_fraction);
  // What the schedule selects is judged on the full run: a confirmation would cost
  // evaluations (outside eta_hat) and change nothing the trade-off reports.
  job.mutable_confirmation()->set_perturbations(0);
  return job;
}

Result<v1::TradeoffResult> RunTradeoff(const v1::JobSpec& base_spec, const TradeoffOptions& options,
                                       JobRunner& runner) {
  const auto start_time = std::chrono::steady_clock::now();
  Result<ResolvedJob> resolved = ResolveJob(base_spec);
  if (!resolved.ok()) return resolved.status();
  const ResolvedJob& base = *resolved;
  const std::uint64_t n = base.spec.perturbations();
  if (options.first_rounds.empty()) {
    return Status::InvalidArgument("first_round: needs at least one M_1, got none");
  }
  for (std::uint64_t m : options.first_rounds) {
    if (m < 1 || m >= n) {
      return Status::InvalidArgument("first_round: each M_1 must be in [1, N - 1] with N = " +
                                     std::to_string(n) + " perturbations, got " +
                                     std::to_string(m));
    }
  }
  if (Status s = CheckNoRepeats("first_round", options.first_rounds); !s.ok()) return s;
  if (Status s = CheckNoRepeats("keep_fraction", options.keep_fractions); !s.ok()) return s;
  if (options.keep_fractions.empty()) {
    return Status::InvalidArgument("keep_fraction: needs at least one R, got none");
  }
  for (double r : options.keep_fractions) {
    if (!std::isfinite(r) || r <= 0 || r > 1) {
      return Status::InvalidArgument("keep_fraction: each R must be in (0, 1], got " +
                                     FormatDouble(r));
    }
  }
  if (options.seeds < 1 || options.seeds > kMaxSeeds) {
    return Status::InvalidArgument("seeds: must be in [1, " + std::to_string(kMaxSeeds) +
                                   "], got " + std::to_string(options.seeds));
  }
  const std::size_t jobs_total =
      (options.first_rounds.size() * options.keep_fractions.size() + 1) * options.seeds;
  if (jobs_total > kMaxTradeoffJobs) {
    return Status::ResourceExhausted("tradeoff: the lists and seeds make " +
                                     std::to_string(jobs_total) + " plans, above the limit of " +
                                     std::to_string(kMaxTradeoffJobs));
  }
  const std::uint64_t first_seed = base.spec.seed();
  if (first_seed > std::numeric_limits<std::uint64_t>::max() - options.seeds) {
    return Status::InvalidArgument("seed: too large for " + std::to_string(options.seeds) +
                                   " consecutive seeds, got " + std::to_string(first_seed));
  }

  // One batch: the full runs first, then every cell's runs, seed fastest.
  std::vector<v1::JobSpec> jobs;
  for (std::uint32_t s = 0; s < options.seeds; ++s) jobs.push_back(FullRunJob(base, first_seed + s));
  for (std::uint64_t m : options.first_rounds) {
    for (double r : options.keep_fractions) {
      for (std::uint32_t s = 0; s < options.seeds; ++s) {
        jobs.push_back(TradeoffJob(base, m, r, first_seed + s));
      }
    }
  }
  Result<std::vector<v1::PlanResult>> results = runner.Run(jobs, options.progress);
  if (!results.ok()) return results.status();

  v1::TradeoffResult out;
  out.set_part_name(base.spec.part().name());
  *out.mutable_job() = base.spec;
  out.set_perturbations(n);
  out.set_candidates(static_cast<std::uint32_t>(base.model.candidates.size()));
  for (std::uint32_t s = 0; s < options.seeds; ++s) {
    const v1::PlanResult& full = (*results)[s];
    out.add_seeds(first_seed + s);
    out.add_q_star_full(full.q_star());
    out.add_best_full(full.best());
  }
  std::size_t next = options.seeds;
  for (std::uint64_t m : options.first_rounds) {
    for (double r : options.keep_fractions) {
      v1::TradeoffCell* cell = out.add_cells();
      cell->set_first_round(static_cast<std::uint32_t>(m));
      cell->set_keep_fraction(r);
      double eta_sum = 0, q_sum = 0, q_worst = std::numeric_limits<double>::infinity();
      for (std::uint32_t s = 0; s < options.seeds; ++s) {
        const v1::PlanResult& full = (*results)[s];
        const v1::PlanResult& adaptive = (*results)[next++];
        const double q_star = full.q_star();
        const double q_picked = full.candidates(static_cast<int>(adaptive.best())).q();
        const double q_hat = q_star > 0 ? q_picked / q_star : 1.0;
        cell->add_eta_hat(adaptive.eta_hat());
        cell->add_q_hat(q_hat);
        cell->add_picked(adaptive.best());
        eta_sum += adaptive.eta_hat();
        q_sum += q_hat;
        q_worst = std::min(q_worst, q_hat);
      }
      cell->set_eta_hat_mean(eta_sum / options.seeds);
      cell->set_q_hat_expected(q_sum / options.seeds);
      cell->set_q_hat_worst(q_worst);
    }
  }
  out.set_jobs(static_cast<std::uint32_t>(jobs.size()));
  out.set_runner(runner.name());
  out.set_wall_time_seconds(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count());
  return out;
}

}  // namespace tolgrasp::analysis
