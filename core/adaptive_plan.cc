#include "core/adaptive_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/format.h"
#include "core/quality.h"

namespace tolgrasp {
namespace {

__extension__ typedef unsigned __int128 Uint128;

// Exact three-way comparison of s1/t1 and s2/t2 (trials 0 means Q = 0): > 0 when the first is
// larger. Integer cross-multiplication, so equal counts always compare equal.
int CompareQuality(std::uint64_t s1, std::uint64_t t1, std::uint64_t s2, std::uint64_t t2) {
  if (t1 == 0) s1 = 0, t1 = 1;
  if (t2 == 0) s2 = 0, t2 = 1;
  const Uint128 left = static_cast<Uint128>(s1) * t2;
  const Uint128 right = static_cast<Uint128>(s2) * t1;
  return (left > right) - (left < right);
}

// SplitMix64's finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
std::uint64_t Mix(std::uint64_t x) {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The tie-breaking draw of candidate `index` at the cut after round `round`: a pure function
// of (tie_seed, round, index), so which tied candidates survive depends on nothing else.
std::uint64_t TieKey(std::uint64_t tie_seed, std::uint32_t round, std::uint32_t index) {
  return Mix(Mix(Mix(tie_seed) ^ round) ^ index);
}

// A product keep_fraction * |G_m| within this relative distance of an integer is that integer:
// 0.1 * 30 evaluates to 3.0000000000000004 and must keep 3, not 4. Real fractions are given
// with far fewer than 9 significant digits, so no intended value is that close to an integer.
constexpr double kKeepRoundingTolerance = 1e-9;

std::size_t KeepCount(double keep_fraction, std::size_t active) {
  const double x = keep_fraction * static_cast<double>(active);
  const double nearest = std::nearbyint(x);
  const double kept = std::abs(x - nearest) <= kKeepRoundingTolerance * std::max(1.0, x)
                          ? nearest
                          : std::ceil(x);
  return std::clamp(static_cast<std::size_t>(kept), std::size_t{1}, active);
}

}  // namespace

Status ValidateSchedule(const ScheduleOptions& schedule) {
  const auto& rounds = schedule.perturbations_per_round;
  if (rounds.empty()) {
    return Status::InvalidArgument("perturbations_per_round: needs at least one round");
  }
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < rounds.size(); ++i) {
    const std::string field = "perturbations_per_round[" + std::to_string(i) + "]";
    if (rounds[i] == 0) return Status::InvalidArgument(field + ": must be > 0, got 0");
    // Indices k must fit in 64 bits with room for shard arithmetic.
    if (rounds[i] > (std::uint64_t{1} << 62) - total) {
      return Status::InvalidArgument(field + ": total number of perturbations overflows");
    }
    total += rounds[i];
  }
  if (!std::isfinite(schedule.keep_fraction) || !(schedule.keep_fraction > 0) ||
      !(schedule.keep_fraction <= 1)) {
    return Status::InvalidArgument("keep_fraction: must be in (0, 1], got " +
                                   FormatDouble(schedule.keep_fraction));
  }
  if (!(schedule.confidence > 0) || !(schedule.confidence < 1)) {
    return Status::InvalidArgument("confidence: must be in (0, 1), got " +
                                   FormatDouble(schedule.confidence));
  }
  const ConvergenceOptions& c = schedule.convergence;
  if (c.enabled) {
    if (c.window == 0) return Status::InvalidArgument("convergence.window: must be >= 1, got 0");
    if (c.check_every == 0) {
      return Status::InvalidArgument("convergence.check_every: must be >= 1, got 0");
    }
    if (!std::isfinite(c.tolerance) || !(c.tolerance > 0)) {
      return Status::InvalidArgument("convergence.tolerance: must be finite and > 0, got " +
                                     FormatDouble(c.tolerance));
    }
  }
  return Status::Ok();
}

AdaptivePlan::AdaptivePlan(std::size_t num_candidates, ScheduleOptions schedule)
    : schedule_(std::move(schedule)), num_candidates_(num_candidates) {
  if (num_candidates == 0) throw std::invalid_argument("AdaptivePlan: no candidates");
  if (num_candidates > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("AdaptivePlan: more than 2^32 - 1 candidates");
  }
  if (Status s = ValidateSchedule(schedule_); !s.ok()) {
    throw std::invalid_argument("AdaptivePlan: " + s.message());
  }
  tallies_.resize(num_candidates);
  active_.resize(num_candidates);
  std::iota(active_.begin(), active_.end(), std::uint32_t{0});
}

bool AdaptivePlan::done() const {
  return converged_ || round_ >= schedule_.perturbations_per_round.size();
}

WorkUnit AdaptivePlan::Next() const {
  if (done()) throw std::logic_error("AdaptivePlan::Next: the plan is done");
  WorkUnit unit;
  unit.round = round_;
  unit.range.begin = next_index_;
  unit.range.end = next_index_ - done_in_round_ + schedule_.perturbations_per_round[round_];
  if (schedule_.convergence.enabled) {
    // Blocks end at fixed multiples of check_every (clipped to the round), whatever the shards.
    const std::uint64_t every = schedule_.convergence.check_every;
    unit.range.end = std::min(unit.range.end, (next_index_ / every + 1) * every);
  }
  unit.active = active_;
  return unit;
}

void AdaptivePlan::Complete(const ShardCounts& counts) {
  const WorkUnit unit = Next();
  if (counts.successes.size() != active_.size()) {
    throw std::invalid_argument("AdaptivePlan::Complete: counts for " +
                                std::to_string(counts.successes.size()) + " candidates, " +
                                std::to_string(active_.size()) + " are active");
  }
  if (counts.evaluated > unit.range.size() || counts.rejected > counts.evaluated) {
    throw std::invalid_argument("AdaptivePlan::Complete: " + std::to_string(counts.evaluated) +
                                " evaluated / " + std::to_string(counts.rejected) +
                                " rejected perturbations for a unit of " +
                                std::to_string(unit.range.size()));
  }
  for (std::size_t i = 0; i < active_.size(); ++i) {
    if (counts.successes[i] > counts.evaluated) {
      throw std::invalid_argument("AdaptivePlan::Complete: successes[" + std::to_string(i) +
                                  "] = " + std::to_string(counts.successes[i]) + " exceeds " +
                                  std::to_string(counts.evaluated) + " evaluated");
    }
  }
  for (std::size_t i = 0; i < active_.size(); ++i) {
    CandidateTally& tally = tallies_[active_[i]];
    tally.successes += counts.successes[i];
    tally.trials += counts.evaluated;
  }
  evaluations_ += counts.evaluated * active_.size();
  evaluated_ += counts.evaluated;
  rejected_ += counts.rejected;
  next_index_ = unit.range.end;
  done_in_round_ += unit.range.size();

  const ConvergenceOptions& c = schedule_.convergence;
  if (c.enabled) {
    const double now = q_star();
    q_star_history_.push_back(now);
    q_star_history_done_.push_back(evaluated_);
    // Compare with Q* at the last block end at least `window` evaluated perturbations ago.
    if (evaluated_ >= c.window) {
      const std::uint64_t then_done = evaluated_ - c.window;
      for (std::size_t h = q_star_history_.size(); h-- > 0;) {
        if (q_star_history_done_[h] <= then_done) {
          if (q_star_history_done_[h] > 0 && std::abs(now - q_star_history_[h]) < c.tolerance) {
            converged_ = true;
          }
          break;
        }
      }
    }
  }

  if (done_in_round_ == schedule_.perturbations_per_round[round_]) {
    if (!converged_ && round_ + 1 < schedule_.perturbations_per_round.size()) Eliminate();
    ++round_;
    done_in_round_ = 0;
  }
}

void AdaptivePlan::Eliminate() {
  const std::size_t keep = KeepCount(schedule_.keep_fraction, active_.size());
  if (keep >= active_.size()) return;
  auto q_greater = [&](std::uint32_t a, std::uint32_t b) {
    return CompareQuality(tallies_[a].successes, tallies_[a].trials, tallies_[b].successes,
                          tallies_[b].trials) > 0;
  };
  std::vector<std::uint32_t> order = active_;
  std::stable_sort(order.begin(), order.end(), q_greater);
  const std::uint32_t cut = order[keep - 1];  // the lowest Q that must survive
  std::vector<std::uint32_t> kept, tied;
  for (std::uint32_t i : order) {
    if (q_greater(i, cut)) {
      kept.push_back(i);
    } else if (!q_greater(cut, i)) {
      tied.push_back(i);
    }
  }
  const std::uint64_t seed = schedule_.tie_seed;
  const std::uint32_t round = round_;
  std::sort(tied.begin(), tied.end(), [&](std::uint32_t a, std::uint32_t b) {
    const std::uint64_t ka = TieKey(seed, round, a), kb = TieKey(seed, round, b);
    return ka < kb || (ka == kb && a < b);
  });
  tied.resize(keep - kept.size());
  kept.insert(kept.end(), tied.begin(), tied.end());
  std::sort(kept.begin(), kept.end());
  std::size_t next = 0;
  for (std::uint32_t i : active_) {
    if (next < kept.size() && kept[next] == i) {
      ++next;
    } else {
      tallies_[i].eliminated_round = static_cast<int>(round_);
    }
  }
  active_ = std::move(kept);
}

std::uint64_t AdaptivePlan::perturbations_total() const {
  const auto& rounds = schedule_.perturbations_per_round;
  return std::accumulate(rounds.begin(), rounds.end(), std::uint64_t{0});
}

std::uint64_t AdaptivePlan::perturbations_done() const { return next_index_; }

std::size_t AdaptivePlan::active_count() const { return active_.size(); }

double AdaptivePlan::q_star() const {
  double best = 0;
  for (std::uint32_t i : active_) {
    best = std::max(best, QualityEstimate(tallies_[i].successes, tallies_[i].trials));
  }
  return best;
}

PlanSummary AdaptivePlan::Summarize() const {
  PlanSummary summary;
  const std::size_t n = num_candidates_;
  summary.tallies = tallies_;
  summary.q.resize(n);
  summary.q_lower.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    summary.q[i] = QualityEstimate(tallies_[i].successes, tallies_[i].trials);
    summary.q_lower[i] =
        ClopperPearsonLower(tallies_[i].successes, tallies_[i].trials, schedule_.confidence);
  }
  // Survivors first (eliminated_round -1 sorts as "latest"), later-eliminated before earlier;
  // within a group by Q (exact), then the lower bound, then index.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), std::uint32_t{0});
  auto group = [&](std::uint32_t i) {
    const int r = tallies_[i].eliminated_round;
    return r < 0 ? std::numeric_limits<int>::max() : r;
  };
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (group(a) != group(b)) return group(a) > group(b);
    const int q = CompareQuality(tallies_[a].successes, tallies_[a].trials,
                                 tallies_[b].successes, tallies_[b].trials);
    if (q != 0) return q > 0;
    if (summary.q_lower[a] != summary.q_lower[b]) return summary.q_lower[a] > summary.q_lower[b];
    return a < b;
  });
  summary.rank.resize(n);
  for (std::size_t r = 0; r < n; ++r) summary.rank[order[r]] = static_cast<std::uint32_t>(r + 1);
  summary.best = order[0];
  summary.q_star = summary.q[summary.best];
  summary.q_star_lower = summary.q_lower[summary.best];
  summary.evaluations = evaluations_;
  summary.perturbations_evaluated = evaluated_;
  summary.perturbations_rejected = rejected_;
  summary.eta_hat = static_cast<double>(evaluations_) /
                    (static_cast<double>(perturbations_total()) * static_cast<double>(n));
  summary.rounds = round_ + (done_in_round_ > 0 ? 1u : 0u);
  summary.converged_early = converged_;
  return summary;
}

}  // namespace tolgrasp
