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
  if ((c.enabled || schedule.trace) && c.check_every == 0) {
    return Status::InvalidArgument("convergence.check_every: must be >= 1, got 0");
  }
  if (c.enabled) {
    if (c.window == 0) return Status::InvalidArgument("convergence.window: must be >= 1, got 0");
    if (!std::isfinite(c.tolerance) || !(c.tolerance > 0)) {
      return Status::InvalidArgument("convergence.tolerance: must be finite and > 0, got " +
                                     FormatDouble(c.tolerance));
    }
  }
  if (schedule.bandit.kind != ScheduleKind::kRounds) {
    if (Status s = ValidateBandit(schedule.bandit); !s.ok()) return s;
    if (rounds.size() != 1) {
      return Status::InvalidArgument(
          std::string("perturbations_per_round: the bandit schedule ") +
          ScheduleKindName(schedule.bandit.kind) + " takes one entry (N), got " +
          std::to_string(rounds.size()) + " rounds");
    }
    if (c.enabled) {
      return Status::InvalidArgument(
          std::string("convergence.enabled: cannot be combined with the bandit schedule ") +
          ScheduleKindName(schedule.bandit.kind) + " (it has its own stopping rule), got true");
    }
  }
  const ConfirmationOptions& confirm = schedule.confirmation;
  if (confirm.perturbations > 0) {
    if (confirm.top == 0) return Status::InvalidArgument("confirmation.top: must be >= 1, got 0");
    if (confirm.perturbations > (std::uint64_t{1} << 62) - total) {
      return Status::InvalidArgument(
          "confirmation.perturbations: N + confirmation perturbations overflows, got " +
          std::to_string(confirm.perturbations));
    }
  }
  return Status::Ok();
}

std::uint64_t PerturbationIndexEnd(const ScheduleOptions& schedule) {
  const auto& rounds = schedule.perturbations_per_round;
  const std::uint64_t n = std::accumulate(rounds.begin(), rounds.end(), std::uint64_t{0});
  // A plan can be confirmed only if it is adaptive or may stop early.
  const bool may_confirm = rounds.size() > 1 || schedule.convergence.enabled ||
                           schedule.bandit.kind != ScheduleKind::kRounds;
  return n + (may_confirm ? schedule.confirmation.perturbations : 0);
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
  if (schedule_.bandit.kind != ScheduleKind::kRounds) {
    bandit_.emplace(num_candidates, perturbations_total(), schedule_.bandit, schedule_.tie_seed);
  }
}

bool AdaptivePlan::selection_done() const {
  if (bandit_) return bandit_->done();
  return converged_ || round_ >= schedule_.perturbations_per_round.size();
}

bool AdaptivePlan::Confirms() const {
  return schedule_.confirmation.perturbations > 0 &&
         (schedule_.perturbations_per_round.size() > 1 || converged_ || bandit_);
}

bool AdaptivePlan::done() const {
  return selection_done() && (!Confirms() || confirmation_done_);
}

WorkUnit AdaptivePlan::Next() const {
  if (done()) throw std::logic_error("AdaptivePlan::Next: the plan is done");
  WorkUnit unit;
  if (selection_done()) {
    unit.round = bandit_ ? bandit_->steps()
                         : static_cast<std::uint32_t>(schedule_.perturbations_per_round.size());
    unit.range.begin = perturbations_total();
    unit.range.end = unit.range.begin + schedule_.confirmation.perturbations;
    unit.active = confirmation_active_;
    unit.confirmation = true;
    return unit;
  }
  if (bandit_) {
    const BanditUnit& b = bandit_->Next();
    unit.round = b.step;
    unit.range = IndexRange{b.begin, b.end};
    unit.active = b.active;
    return unit;
  }
  unit.round = round_;
  unit.range.begin = next_index_;
  unit.range.end = next_index_ - done_in_round_ + schedule_.perturbations_per_round[round_];
  if (schedule_.convergence.enabled || schedule_.trace) {
    // Blocks end at fixed multiples of check_every (clipped to the round), whatever the shards.
    const std::uint64_t every = schedule_.convergence.check_every;
    unit.range.end = std::min(unit.range.end, (next_index_ / every + 1) * every);
  }
  unit.active = active_;
  return unit;
}

void AdaptivePlan::Complete(const ShardCounts& counts) {
  const WorkUnit unit = Next();
  if (counts.successes.size() != unit.active.size()) {
    throw std::invalid_argument("AdaptivePlan::Complete: counts for " +
                                std::to_string(counts.successes.size()) + " candidates, " +
                                std::to_string(unit.active.size()) + " are active");
  }
  if (counts.evaluated > unit.range.size() || counts.rejected > counts.evaluated) {
    throw std::invalid_argument("AdaptivePlan::Complete: " + std::to_string(counts.evaluated) +
                                " evaluated / " + std::to_string(counts.rejected) +
                                " rejected perturbations for a unit of " +
                                std::to_string(unit.range.size()));
  }
  for (std::size_t i = 0; i < unit.active.size(); ++i) {
    if (counts.successes[i] > counts.evaluated) {
      throw std::invalid_argument("AdaptivePlan::Complete: successes[" + std::to_string(i) +
                                  "] = " + std::to_string(counts.successes[i]) + " exceeds " +
                                  std::to_string(counts.evaluated) + " evaluated");
    }
  }
  if (unit.confirmation) {
    // Held out: never folded into the tallies that rank and select.
    confirmation_counts_ = counts;
    confirmation_done_ = true;
    return;
  }
  if (bandit_) {
    const std::size_t points = bandit_->points().size();
    bandit_->Complete(counts);
    if (schedule_.trace && bandit_->points().size() > points) {
      const BanditPoint& p = bandit_->points().back();
      const std::uint64_t s = bandit_->successes()[p.leader], t = bandit_->trials()[p.leader];
      trace_.push_back(TracePoint{p.perturbations, QualityEstimate(s, t),
                                  ClopperPearsonLower(s, t, schedule_.confidence), p.leader,
                                  p.chosen});
    }
    if (selection_done() && Confirms()) FixConfirmation();
    return;
  }
  for (std::size_t i = 0; i < active_.size(); ++i) {
    CandidateTally& tally = tallies_[active_[i]];
    tally.successes += counts.successes[i];
    tally.trials += counts.evaluated;
  }
  evaluations_ += counts.evaluated * active_.size();
  valid_evaluations_ += (counts.evaluated - counts.rejected) * active_.size();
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
          // A plan whose last block is done ran to N: that is not an early stop (and gets no
          // confirmation unless it is adaptive).
          if (q_star_history_done_[h] > 0 && std::abs(now - q_star_history_[h]) < c.tolerance &&
              next_index_ < perturbations_total()) {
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
  if (schedule_.trace) RecordTracePoint();
  if (selection_done() && Confirms()) FixConfirmation();
}

void AdaptivePlan::FixConfirmation() {
  // Fixed here, once: the top candidates by the final selection rank, ascending.
  const std::vector<std::uint32_t> order = RankOrder(LowerBounds());
  const std::size_t k = std::min<std::size_t>(schedule_.confirmation.top, order.size());
  confirmation_active_.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k));
  std::sort(confirmation_active_.begin(), confirmation_active_.end());
}

void AdaptivePlan::RecordTracePoint() {
  // g* by the summary's rule: it is a survivor, survivors share their trials, so the first
  // (smallest) index with the largest exact Q is rank 1.
  std::uint32_t best = active_.front();
  for (std::uint32_t i : active_) {
    if (CompareQuality(tallies_[i].successes, tallies_[i].trials, tallies_[best].successes,
                       tallies_[best].trials) > 0) {
      best = i;
    }
  }
  const CandidateTally& t = tallies_[best];
  trace_.push_back(TracePoint{evaluated_, QualityEstimate(t.successes, t.trials),
                              ClopperPearsonLower(t.successes, t.trials, schedule_.confidence),
                              best, static_cast<std::uint32_t>(active_.size())});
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

std::uint64_t AdaptivePlan::perturbations_done() const {
  return bandit_ ? bandit_->frontier() : next_index_;
}

std::size_t AdaptivePlan::active_count() const {
  return bandit_ ? bandit_->pullable() : active_.size();
}

double AdaptivePlan::q_star() const {
  if (bandit_) {
    const std::uint32_t g = bandit_->Leader();
    return QualityEstimate(bandit_->successes()[g], bandit_->trials()[g]);
  }
  double best = 0;
  for (std::uint32_t i : active_) {
    best = std::max(best, QualityEstimate(tallies_[i].successes, tallies_[i].trials));
  }
  return best;
}

std::vector<double> AdaptivePlan::LowerBounds() const {
  // Memoised by (successes, trials): candidates share a few trial counts, so this computes
  // at most a few times N + 1 distinct bounds, each identical to ClopperPearsonLower's.
  std::vector<double> q_lower(num_candidates_);
  if (bandit_) {
    // Bandit candidates have nearly as many distinct trial counts as candidates: a table per
    // count would cost more than it saves, so each bound is computed directly.
    for (std::size_t i = 0; i < num_candidates_; ++i) {
      q_lower[i] = ClopperPearsonLower(bandit_->successes()[i], bandit_->trials()[i],
                                       schedule_.confidence);
    }
    return q_lower;
  }
  ClopperPearsonCache cache(schedule_.confidence);
  for (std::size_t i = 0; i < num_candidates_; ++i) {
    q_lower[i] = cache.Lower(tallies_[i].successes, tallies_[i].trials);
  }
  return q_lower;
}

std::vector<std::uint32_t> AdaptivePlan::RankOrder(const std::vector<double>& q_lower) const {
  if (bandit_) return bandit_->RankOrder();
  // Survivors first (eliminated_round -1 sorts as "latest"), later-eliminated before earlier;
  // within a group by Q (exact), then the lower bound, then index.
  std::vector<std::uint32_t> order(num_candidates_);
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
    if (q_lower[a] != q_lower[b]) return q_lower[a] > q_lower[b];
    return a < b;
  });
  return order;
}

PlanSummary AdaptivePlan::Summarize() const {
  PlanSummary summary;
  const std::size_t n = num_candidates_;
  summary.tallies = tallies_;
  if (bandit_) {
    for (std::size_t i = 0; i < n; ++i) {
      summary.tallies[i].successes = bandit_->successes()[i];
      summary.tallies[i].trials = bandit_->trials()[i];
    }
  }
  summary.q.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    summary.q[i] = QualityEstimate(summary.tallies[i].successes, summary.tallies[i].trials);
  }
  summary.q_lower = LowerBounds();
  const std::vector<std::uint32_t> order = RankOrder(summary.q_lower);
  summary.rank.resize(n);
  for (std::size_t r = 0; r < n; ++r) summary.rank[order[r]] = static_cast<std::uint32_t>(r + 1);
  summary.best = order[0];
  summary.q_star_selection = summary.q[summary.best];
  summary.q_star_selection_lower = summary.q_lower[summary.best];
  summary.q_star = summary.q_star_selection;
  summary.q_star_lower = summary.q_star_selection_lower;
  summary.evaluations = evaluations_;
  summary.valid_evaluations = valid_evaluations_;
  summary.perturbations_evaluated = evaluated_;
  summary.perturbations_rejected = rejected_;
  summary.eta_hat = static_cast<double>(evaluations_) /
                    (static_cast<double>(perturbations_total()) * static_cast<double>(n));
  summary.rounds = round_ + (done_in_round_ > 0 ? 1u : 0u);
  summary.converged_early = converged_;
  if (bandit_) {
    summary.evaluations = bandit_->evaluations();
    summary.valid_evaluations = bandit_->valid_evaluations();
    summary.perturbations_evaluated = bandit_->frontier_evaluated();
    summary.perturbations_rejected = bandit_->frontier_rejected();
    summary.eta_hat = static_cast<double>(summary.evaluations) /
                      (static_cast<double>(perturbations_total()) * static_cast<double>(n));
    summary.rounds = bandit_->steps();
    summary.bandit = true;
    summary.pulls = bandit_->pulls();
    summary.bandit_lower = bandit_->lower();
    summary.bandit_upper = bandit_->upper();
    summary.stopped_confident = bandit_->stopped_confident();
    summary.leader_lower = bandit_->leader_lower();
    summary.challenger_upper = bandit_->challenger_upper();
    summary.bandit_points = bandit_->points();
  }

  if (selection_done() && Confirms()) {
    summary.confirmation_range.begin = perturbations_total();
    summary.confirmation_range.end = summary.confirmation_range.begin +
                                     schedule_.confirmation.perturbations;
  }
  if (confirmation_done_) {
    const ShardCounts& c = confirmation_counts_;
    for (std::size_t r = 0; r < n; ++r) {  // rank order: g* first
      const auto it = std::lower_bound(confirmation_active_.begin(), confirmation_active_.end(),
                                       order[r]);
      if (it == confirmation_active_.end() || *it != order[r]) continue;
      const std::uint64_t s = c.successes[static_cast<std::size_t>(it - confirmation_active_.begin())];
      summary.confirmation.push_back(ConfirmationTally{
          order[r], s, c.evaluated, QualityEstimate(s, c.evaluated),
          ClopperPearsonLower(s, c.evaluated, schedule_.confidence)});
    }
    summary.confirmation_perturbations_evaluated = c.evaluated;
    summary.confirmation_perturbations_rejected = c.rejected;
    summary.confirmation_evaluations = c.evaluated * confirmation_active_.size();
    summary.confirmation_valid_evaluations = (c.evaluated - c.rejected) * confirmation_active_.size();
    summary.confirmed = c.evaluated > 0;
    if (summary.confirmed) {
      summary.q_star = summary.confirmation.front().q;
      summary.q_star_lower = summary.confirmation.front().q_lower;
    }
  }

  summary.trace = trace_;
  if (!trace_.empty()) {
    std::size_t first = trace_.size() - 1;
    while (first > 0 && trace_[first - 1].best == trace_.back().best) --first;
    summary.trace_settled_at = trace_[first].perturbations;
  }
  return summary;
}

}  // namespace tolgrasp
