// The adaptive schedule of Algorithm 1 as a state machine that any executor drives: the local
// planner (threads) and the coordinator (shards on workers) both ask it for the next unit of
// work, evaluate it however they like, and hand back the integer counts. Same counts in, same
// result out, bit for bit.
//
// Rounds: round m evaluates perturbations_per_round[m] consecutive indices on the candidates
// still active; after every round but the last, all but ceil(keep_fraction * |G_m|) candidates
// (ranked by Q so far) are eliminated, ties at the cut broken by a draw seeded from the job seed.
// With convergence enabled, rounds are cut into blocks of check_every perturbations and the plan
// stops early once Q* moved less than `tolerance` over the last `window` perturbations
// (Section V-D). Block boundaries are fixed indices, so early stopping is shard-independent.
//
// Exact rules (docs/model.md repeats them):
//   - Q so far = successes / trials. All candidates active in a round have the same trials,
//     so ranking compares integer counts exactly (cross-multiplied), never rounded doubles.
//   - Cut after round m (0-based) unless it is the last: keep K = max(1, ceil(keep_fraction *
//     |G_m|)) (a product within 1e-9 of an integer counts as that integer). Every candidate
//     with Q above the K-th best survives; of those tied with it, the ones with the smallest
//     TieKey(tie_seed, m, index) fill the remaining places (a SplitMix64 hash: a seeded random
//     permutation of the tied set that depends on nothing but (tie_seed, m, index)).
//   - Convergence: Q* = max Q over the active candidates (the best one always survives a cut,
//     so a cut leaves Q* unchanged). Q* is recorded after every completed unit (block). The
//     plan stops after a block when at least `window` perturbations have been evaluated and
//     |Q*_now - Q*_then| < tolerance, where Q*_then is the record at the last block end with
//     at most (evaluated - window) evaluated perturbations, and at least one. No cut is made
//     once converged. Blocks are [j * check_every, (j + 1) * check_every) clipped to rounds.
//   - Counts: Complete() accepts counts.evaluated <= Next().range.size() (first-k collection);
//     the indices of the unit are consumed either way. Rejected perturbations count as
//     evaluated failures for every active candidate (they are in `evaluated`, not in
//     successes), so Q stays a lower bound.
//   - Summary rank: survivors by Q desc, then q_lower desc, then index; after them the
//     eliminated ones, later-eliminated first, each group ordered the same way. best = rank 1.
//   - Trace (schedule.trace): units are cut into the same blocks as convergence uses, and
//     after every completed block (and the cut that may follow it) the plan records Q*, its
//     lower bound and g* by the summary's rule (g* is always a survivor; survivors share their
//     trials, so equal Q means equal counts and the first such index wins), with the
//     perturbations evaluated so far and the number of active candidates. Blocks are fixed
//     indices, so the trace is the same for any executor and sharding.
//   - Confirmation (winner's curse, docs/model.md): when the selection was adaptive (more
//     than one round) or stopped early, and confirmation.perturbations = C > 0, one more unit
//     follows the selection: the top min(confirmation.top, |G_1|) candidates by summary rank
//     (g* first) on the fresh indices [N, N + C), N = perturbations_total(). Perturbation k
//     is a pure function of (seed, k), so these draws are independent of every draw the
//     selection saw. Its counts are kept apart (they never change a rank or g*); the summary
//     reports g*'s confirmed Q and bound as q_star / q_star_lower and the selection's as
//     q_star_selection / q_star_selection_lower. A confirmation unit completed with 0
//     evaluated perturbations (degenerate first-k) confirms nothing: q_star stays the
//     selection's and `confirmed` is false. Non-adaptive plans that ran to N get no such unit:
//     their Q* is the max over candidates of estimates on the same data (biased upwards).
//   - Bandit schedules (bandit.kind thompson or lucb, core/bandit_schedule.h): the selection
//     is a BanditSelection on N = perturbations_per_round[0] (exactly one entry; convergence
//     must be off). WorkUnit.round is then the bandit step (0 = the warm-up of every
//     candidate), candidates have unequal trials, the rank and g* are the bandit's (largest
//     anytime lower bound first), no candidate is ever eliminated (eliminated_round -1), and
//     the confirmation unit always follows (when C > 0), on [N, N + C) as above.
//     perturbations_evaluated / _rejected count the distinct indices [0, frontier) once.
// Preconditions are checked: violating one throws std::invalid_argument / std::logic_error
// naming the values. Not thread-safe; drive it from one thread.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/bandit_schedule.h"
#include "core/shard.h"
#include "core/status.h"

namespace tolgrasp {

struct ConvergenceOptions {
  bool enabled = false;
  std::uint32_t window = 50;       // perturbations
  double tolerance = 0.01;         // absolute change in Q*
  std::uint32_t check_every = 10;  // perturbations per block
};

// The held-out evaluation after an adaptive or early-stopped selection (see above).
struct ConfirmationOptions {
  std::uint64_t perturbations = 0;  // C: fresh indices [N, N + C); 0 disables
  std::uint32_t top = 5;            // candidates confirmed, by selection rank; >= 1 if C > 0
};

struct ScheduleOptions {
  std::vector<std::uint64_t> perturbations_per_round;  // M; its sum is N. One entry = non-adaptive
  double keep_fraction = 0.1;                          // in (0, 1]
  std::uint64_t tie_seed = 1;                          // seeds the tie-breaking draws
  ConvergenceOptions convergence;
  double confidence = 0.95;
  bool trace = false;  // record Q* and g* after every block of convergence.check_every
  ConfirmationOptions confirmation;
  BanditOptions bandit;  // kind kRounds (default): the rounds above
};

// Errors name "perturbations_per_round[i]", "keep_fraction", "convergence.window",
// "confirmation.top", ...
Status ValidateSchedule(const ScheduleOptions& schedule);

// One past the largest perturbation index any unit of this schedule may ask for: N + C if
// the plan may be confirmed (adaptive, or convergence enabled), else N. Executors that check
// ranges (the worker) accept [0, PerturbationIndexEnd).
std::uint64_t PerturbationIndexEnd(const ScheduleOptions& schedule);

struct WorkUnit {
  std::uint32_t round = 0;              // 0-based; the confirmation unit: the number of rounds
  IndexRange range;                     // perturbation indices to evaluate
  std::vector<std::uint32_t> active;    // candidate indices, ascending
  bool confirmation = false;            // the held-out unit after the selection
};

struct CandidateTally {
  std::uint64_t successes = 0;
  std::uint64_t trials = 0;             // perturbations it was evaluated on
  int eliminated_round = -1;            // round after which it was removed, -1 if never
};

// Q* and g* after one block of the selection (schedule.trace).
struct TracePoint {
  std::uint64_t perturbations = 0;  // perturbations evaluated so far (first-k: reduced ones)
  double q_star = 0;                // Q of g* so far
  double q_star_lower = 0;          // its one-sided Clopper-Pearson bound
  std::uint32_t best = 0;           // g* so far
  std::uint32_t active = 0;         // candidates still active after the block (and its cut)
};

// One candidate's held-out counts on the confirmation indices.
struct ConfirmationTally {
  std::uint32_t candidate = 0;
  std::uint64_t successes = 0;
  std::uint64_t trials = 0;         // confirmation perturbations it was evaluated on
  double q = 0;
  double q_lower = 0;
};

struct PlanSummary {
  std::vector<CandidateTally> tallies;  // per candidate of G_1
  std::vector<double> q;                // Q per candidate
  std::vector<double> q_lower;          // lower confidence bound per candidate
  std::vector<std::uint32_t> rank;      // 1 = best (by Q among survivors first, then others)
  std::uint32_t best = 0;               // g* (always the selection's)
  double q_star = 0;                    // g*'s confirmed Q if confirmed, else its selection Q
  double q_star_lower = 0;              // ... and the matching lower bound
  double q_star_selection = 0;          // g*'s Q on the selection's own perturbations
  double q_star_selection_lower = 0;
  std::uint64_t evaluations = 0;        // eta: grasp evaluations of the selection
  // The selection's evaluations on perturbations that were not rejected: per unit,
  // (evaluated - rejected) x active. Rejected perturbations cost no mechanics (they count as
  // failures without any evaluation), so rates are honest only over these.
  std::uint64_t valid_evaluations = 0;
  std::uint64_t perturbations_evaluated = 0;
  std::uint64_t perturbations_rejected = 0;
  double eta_hat = 0;                   // eta / (N * |G_1|)
  std::uint32_t rounds = 0;             // rounds (at least partly) evaluated
  bool converged_early = false;
  // Confirmation: `confirmed` when the unit ran on at least one perturbation.
  bool confirmed = false;
  IndexRange confirmation_range;        // [N, N + C) when a confirmation unit was planned
  std::vector<ConfirmationTally> confirmation;  // in selection-rank order (g* first)
  std::uint64_t confirmation_perturbations_evaluated = 0;
  std::uint64_t confirmation_perturbations_rejected = 0;
  std::uint64_t confirmation_evaluations = 0;   // grasp evaluations of the confirmation
  std::uint64_t confirmation_valid_evaluations = 0;  // ... on its non-rejected perturbations
  // Trace (schedule.trace): one point per completed selection block.
  std::vector<TracePoint> trace;
  // Perturbations after which g* never changed again: the first point's count of the final
  // run of points whose best equals the last point's; 0 without a trace.
  std::uint64_t trace_settled_at = 0;
  // Bandit schedules only (schedule.bandit.kind != kRounds); empty / false otherwise.
  bool bandit = false;
  std::vector<std::uint32_t> pulls;   // per candidate: units it was evaluated in
  std::vector<double> bandit_lower;   // per candidate: the anytime bounds of the stopping rule
  std::vector<double> bandit_upper;
  bool stopped_confident = false;     // the stopping rule held (else budget or N ran out)
  double leader_lower = 0;            // L_g and max_{a != g} U_a after the last step
  double challenger_upper = 0;
  std::vector<BanditPoint> bandit_points;  // one per step (evaluations, frontier, leader)
};

class AdaptivePlan {
 public:
  // REQUIRES: ValidateSchedule(schedule).ok(), num_candidates > 0.
  AdaptivePlan(std::size_t num_candidates, ScheduleOptions schedule);

  bool done() const;
  // The selection is over (every round ran, or it converged); only the confirmation unit, if
  // any, is left.
  bool selection_done() const;
  // The next unit of work. REQUIRES: !done().
  WorkUnit Next() const;
  // Folds in the counts for Next(): counts.successes is parallel to Next().active and
  // counts.evaluated is how many perturbations they rest on (first-k may use fewer than
  // Next().range.size()). Eliminates and advances; the confirmation unit's counts are kept
  // apart from the selection's. REQUIRES: !done().
  void Complete(const ShardCounts& counts);

  std::uint64_t perturbations_total() const;  // N
  std::uint64_t perturbations_done() const;   // selection indices consumed (evaluated or not)
  std::size_t active_count() const;
  double q_star() const;                      // the selection's Q* so far
  PlanSummary Summarize() const;

 private:
  void Eliminate();  // the cut after round round_ (REQUIRES: not the last round)
  bool Confirms() const;  // a confirmation unit follows this (finished) selection
  void FixConfirmation();  // picks the confirmed candidates once the selection is done
  // Every candidate in summary-rank order, given the lower bounds of all candidates.
  std::vector<std::uint32_t> RankOrder(const std::vector<double>& q_lower) const;
  std::vector<double> LowerBounds() const;
  void RecordTracePoint();

  std::vector<CandidateTally> tallies_;
  std::vector<std::uint32_t> active_;  // ascending
  ScheduleOptions schedule_;
  std::uint32_t round_ = 0;
  std::uint64_t done_in_round_ = 0;    // perturbation indices of the current round consumed
  std::uint64_t next_index_ = 0;       // first perturbation index of the next unit
  std::uint64_t evaluated_ = 0, rejected_ = 0, evaluations_ = 0, valid_evaluations_ = 0;
  std::vector<double> q_star_history_;  // Q* after each completed block (convergence)
  std::vector<std::uint64_t> q_star_history_done_;  // evaluated_ at that block's end
  bool converged_ = false;
  std::size_t num_candidates_ = 0;
  std::vector<TracePoint> trace_;
  // Confirmation: the candidates (ascending), fixed when the selection ends, and their counts.
  std::vector<std::uint32_t> confirmation_active_;
  ShardCounts confirmation_counts_;
  bool confirmation_done_ = false;
  std::optional<BanditSelection> bandit_;  // set for a bandit schedule
};

}  // namespace tolgrasp
