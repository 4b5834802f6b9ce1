// Bandit schedules for the selection (issue 9 section 6): instead of the paper's rounds, which
// evaluate every surviving candidate on the same perturbations, each step picks a few
// candidates from their counts and evaluates each of them on its own next block of fresh
// perturbation indices. AdaptivePlan (core/adaptive_plan.h) drives this state machine when
// ScheduleOptions.bandit.kind is not kRounds, so the local planner and the coordinator see the
// same WorkUnits and get the same result bit for bit.
//
// Exact rules (docs/model.md, "Bandit schedules", repeats them):
//   - Perturbations per candidate are a prefix: candidate a has consumed the indices
//     [0, cursor_a). Its first pull is the warm-up [0, initial) (step 0: every candidate in
//     one unit); pull j >= 2 is [initial + (j - 2) * block, ...) clipped to N. So no index is
//     ever evaluated twice for one candidate, cursor_a <= N, and the data of a candidate with
//     t trials are the full run's first t perturbations (without first-k shortfalls). A unit
//     completed with fewer evaluated perturbations than its range (first-k) consumes the
//     whole range; trials grow by what was evaluated.
//   - A step chooses a set S of candidates (below), then emits one unit per distinct cursor in
//     S (ascending cursor, candidates ascending): every unit is a range x candidates, as for
//     the rounds. After the last unit of a step the stopping rule is checked, then the next
//     step is chosen.
//   - Confidence bounds: after its j-th pull (j >= 1) with s successes in t trials, candidate
//     a has L_a <= Q_a <= U_a with the Chernoff-KL bounds (Kaufmann & Kalyanakrishnan 2013)
//     at level alpha = delta / (K j (j + 1)) per side pair:
//       L_a = min{q <= s/t : t kl(s/t, q) <= log(2 / alpha)},
//       U_a = max{q >= s/t : t kl(s/t, q) <= log(2 / alpha)},
//     kl the Bernoulli relative entropy; before any trial [0, 1]. Each side fails with
//     probability <= alpha / 2 (Chernoff), and sum over a and j of alpha is delta, so with
//     probability >= 1 - delta every bound holds at every step (any allocation rule). The
//     bisection returns the outer end of its bracket, so rounding never narrows a bound.
//   - Leader (g* at any time, and rank 1): the largest L_a; ties by exact Q = s/t, then the
//     smaller index.
//   - Stopping rule (both schedules): stop after a step when L_g >= max_{a != g} U_a - epsilon
//     for the leader g. With probability >= 1 - delta the stopped leader is epsilon-best:
//     Q_g >= Q_a - epsilon for every a. Also stop when evaluations >= max_evaluations (if set;
//     the last step may overshoot by at most batch * block) or when no candidate is open
//     (below). `stopped_confident` tells which.
//   - Open candidates: a != g is open while cursor_a < N and U_a > L_g - epsilon (otherwise,
//     with the bounds holding, it is not epsilon-better than g and more of its trials cannot
//     make the rule hold); g is open while cursor_g < N and some a != g has U_a > L_g -
//     epsilon. No open candidate ends the selection (stopped_confident false: N ran out for
//     the candidates still in doubt).
//   - thompson: draw theta_a ~ Beta(1 + s_a, 1 + t_a - s_a) for every open candidate;
//     S = the `batch` largest draws (ties by smaller index). Draws come from a SplitMix64
//     hash of (seed, step, candidate, draw number): Gamma variates by Marsaglia-Tsang on
//     Box-Muller normals, so they are a pure function of the counts and (seed, step).
//   - lucb (LUCB1, Kalyanakrishnan et al. 2012, batched): S = the leader (if open) and the
//     open candidates a != g of largest U_a (ties by smaller index), `batch` in all.
//   - Ranking: by L desc, then exact Q desc, then index. Every candidate keeps its own trials;
//     Q = s/t on them.
// Not thread-safe; drive it from one thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/shard.h"
#include "core/status.h"

namespace tolgrasp {

enum class ScheduleKind { kRounds, kThompson, kLucb, kTopTwo };

// "rounds", "thompson", "lucb", "top-two".
const char* ScheduleKindName(ScheduleKind kind);

// What the confidence bounds of the stopping rule bound (see the rules above).
enum class BanditBound {
  kPopulation,  // Q_a = the candidate's success probability p_a (Chernoff-KL bounds)
  kFullRun,     // Q_a = the full run's Q: its success count on all N perturbations, over N
};

// "population", "full-run".
const char* BanditBoundName(BanditBound bound);

// The exploration rate beta of the bounds (see the rules above).
enum class BanditExploration {
  kUnion,      // beta = log(2 K j (j + 1) / delta): every bound at every step holds w.p. 1 - delta
  kHeuristic,  // beta = log((1 + log t) / delta), t the candidate's trials: no union over
               // candidates and pulls, so no guarantee (Garivier & Kaufmann 2016's experiments)
};

// "union", "heuristic".
const char* BanditExplorationName(BanditExploration exploration);

struct BanditOptions {
  ScheduleKind kind = ScheduleKind::kRounds;
  std::uint32_t batch = 8;            // candidates chosen per step, >= 1
  std::uint64_t block = 10;           // perturbations per pull after the warm-up, >= 1
  std::uint64_t initial = 2;          // warm-up: every candidate on [0, initial), >= 1
  double delta = 0.05;                // error probability of the stopping rule, (0, 1)
  double epsilon = 0.02;              // tolerance of the stopping rule (absolute Q), [0, 1)
  double epsilon_relative = 0;        // tolerance relative to the challenger's U, [0, 1)
  BanditBound bound = BanditBound::kPopulation;
  BanditExploration exploration = BanditExploration::kUnion;
  std::uint64_t max_evaluations = 0;  // evaluation budget of the selection; 0 = none
};

// Errors name "bandit.batch", "bandit.block", "bandit.initial", "bandit.delta",
// "bandit.epsilon", "bandit.epsilon_relative". Only checked for a bandit kind.
Status ValidateBandit(const BanditOptions& options);

// The Chernoff-KL confidence interval of s successes in t trials at exploration rate beta
// (= log(2 / alpha)): [0, 1] when t == 0. Exposed for tests.
struct KlInterval {
  double lower = 0;
  double upper = 1;
};
KlInterval KlConfidenceInterval(std::uint64_t successes, std::uint64_t trials, double beta);

// Hypergeometric tails: X = successes among `draws` drawn without replacement from a
// population of `population` with `marked` successes. Returns P(X <= x) and P(X >= x)
// (each 1 outside the support on its side, 0 beyond it on the other), computed by the pmf
// recurrence from the mode (no overflow; relative terms below 1e-30 dropped). Exposed for tests.
struct HypergeometricTails {
  double at_most = 0;   // P(X <= x)
  double at_least = 0;  // P(X >= x)
};
HypergeometricTails HypergeometricTail(std::uint64_t x, std::uint64_t population,
                                       std::uint64_t marked, std::uint64_t draws);

// The exact finite-population interval of the full run's success count S given `successes`
// in `trials` of its `population` perturbations (the trials a uniform subset, as a prefix of
// exchangeable draws is): [S_lo, S_hi] = the S whose one-sided tails at `successes` are both
// > alpha_half. Each side fails with probability <= alpha_half; trials == population gives
// the point S = successes. Exposed for tests.
struct CountInterval {
  std::uint64_t lower = 0;
  std::uint64_t upper = 0;
};
CountInterval FullRunCountInterval(std::uint64_t successes, std::uint64_t trials,
                                   std::uint64_t population, double alpha_half);

// A Beta(a, b) variate (a, b >= 1) from the hash stream `key` (a pure function of its inputs).
double BetaDraw(double a, double b, std::uint64_t key);

struct BanditUnit {
  std::uint32_t step = 0;
  std::uint64_t begin = 0, end = 0;   // perturbation indices
  std::vector<std::uint32_t> active;  // ascending
};

struct BanditPoint {  // after one completed step
  std::uint64_t evaluations = 0;
  std::uint64_t perturbations = 0;  // distinct indices evaluated so far (the frontier)
  std::uint32_t leader = 0;
  std::uint32_t chosen = 0;         // candidates pulled in the step
};

class BanditSelection {
 public:
  // REQUIRES: ValidateBandit(options).ok(), kind != kRounds, num_candidates > 0, n >= 1.
  BanditSelection(std::size_t num_candidates, std::uint64_t n, const BanditOptions& options,
                  std::uint64_t seed);

  bool done() const { return done_; }
  const BanditUnit& Next() const { return queue_.front(); }  // REQUIRES: !done()
  // counts are validated by the caller (AdaptivePlan::Complete).
  void Complete(const ShardCounts& counts);

  std::uint32_t Leader() const;
  std::vector<std::uint32_t> RankOrder() const;  // every candidate, rank 1 first

  const std::vector<std::uint64_t>& successes() const { return successes_; }
  const std::vector<std::uint64_t>& trials() const { return trials_; }
  const std::vector<std::uint64_t>& cursors() const { return cursors_; }
  const std::vector<std::uint32_t>& pulls() const { return pulls_; }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  std::uint64_t evaluations() const { return evaluations_; }
  std::uint64_t valid_evaluations() const { return valid_evaluations_; }
  std::uint64_t frontier() const { return frontier_; }           // distinct indices evaluated
  std::uint64_t frontier_evaluated() const { return frontier_evaluated_; }
  std::uint64_t frontier_rejected() const { return frontier_rejected_; }
  std::uint32_t steps() const { return steps_done_; }
  std::size_t pullable() const;                                   // candidates with cursor < N
  bool stopped_confident() const { return stopped_confident_; }
  // The stopping statistic after the last step: L_g and max_{a != g} U_a (0 with one candidate).
  double leader_lower() const;
  double challenger_upper() const;
  const std::vector<BanditPoint>& points() const { return points_; }

 private:
  void UpdateBounds(std::uint32_t a);
  // With the bounds holding, a (!= g) cannot be more than the tolerance better than g:
  // (1 - epsilon_relative) U_a - epsilon <= L_g.
  bool Settled(std::uint32_t a, std::uint32_t g) const;
  // A Thompson draw of candidate a's Q for stream `key` (the full run's fraction under
  // kFullRun: its known successes plus theta times its untried perturbations, over N).
  double Draw(std::uint32_t a, std::uint64_t key) const;
  void EndStep();
  std::vector<std::uint32_t> Choose() const;
  void Enqueue(const std::vector<std::uint32_t>& chosen);
  bool LeaderBefore(std::uint32_t a, std::uint32_t b) const;  // a ranks before b

  std::size_t k_;
  std::uint64_t n_;
  BanditOptions options_;
  std::uint64_t seed_;
  std::vector<std::uint64_t> successes_, trials_, cursors_;
  std::vector<std::uint32_t> pulls_;
  std::vector<double> lower_, upper_;
  std::vector<BanditUnit> queue_;  // the current step's units still to evaluate, front first
  std::uint32_t step_ = 0;         // the step being evaluated
  std::uint32_t steps_done_ = 0;
  std::uint32_t step_chosen_ = 0;
  std::uint64_t evaluations_ = 0, valid_evaluations_ = 0;
  std::uint64_t frontier_ = 0, frontier_evaluated_ = 0, frontier_rejected_ = 0;
  bool done_ = false;
  bool stopped_confident_ = false;
  std::vector<BanditPoint> points_;
};

}  // namespace tolgrasp
