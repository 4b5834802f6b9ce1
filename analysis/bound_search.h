// The one-dimensional search of the bound study: the largest sigma at which a quality
// function Q(sigma) stays >= a threshold, by bracketing then bisection. Q(sigma) is evaluated
// with common random numbers (tolerance_groups.h), so it is a deterministic step function that
// falls with sigma, though not strictly monotonically: a larger spread can rescue a sample.
// The search therefore verifies its answer: after bisecting to [bound, above] with
// above - bound <= relative_precision * above, it evaluates 1.25 * bound and, if Q is still
// >= the threshold there, searches upward again from that point. So on return
//   Q(bound) >= threshold, Q(above) < threshold, above - bound <= precision * above,
//   and Q(min(1.25 bound, cap)) < threshold,
// unless the threshold is never crossed below the cap (reached() false: bound = cap) or Q is
// below the threshold even at sigma 0 (attainable() false: bound = 0).
//
// A state machine, so a study can step many searches in lockstep and hand all their next
// sigmas to a runner as one batch. Pure; no I/O.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace tolgrasp::analysis {

struct BoundSearchOptions {
  double threshold = 0.9;           // in (0, 1]
  double start = 1;                 // first sigma, > 0 (the part's own sigma, typically)
  double cap = 1;                   // >= start: never evaluate above it
  double relative_precision = 0.01; // in (0, 1)
  // Descending from `start`, give up at start * min_fraction and try sigma = 0.
  double min_fraction = 1.0 / 1024;
};

class BoundSearch {
 public:
  explicit BoundSearch(const BoundSearchOptions& options);

  bool done() const { return phase_ == Phase::kDone; }
  // The sigma to evaluate next. REQUIRES: !done().
  double next() const { return next_; }
  // Q at next(). REQUIRES: !done().
  void Feed(double q);

  // Valid once done().
  bool reached() const { return reached_; }
  bool attainable() const { return attainable_; }
  double bound() const { return lo_; }
  double q_at_bound() const { return q_lo_; }
  double above() const { return hi_; }          // 0 when !reached()
  double q_above() const { return q_hi_; }      // 0 when !reached()
  // Every (sigma, Q) fed, in order.
  const std::vector<std::pair<double, double>>& visited() const { return visited_; }

 private:
  enum class Phase { kStart, kUp, kDown, kZero, kBisect, kVerify, kDone };
  void StartBisect();
  void GoUpFrom(double sigma, double q);

  BoundSearchOptions options_;
  Phase phase_ = Phase::kStart;
  double next_ = 0;
  double lo_ = 0, q_lo_ = 0, hi_ = 0, q_hi_ = 0;
  bool have_hi_ = false;
  bool reached_ = true, attainable_ = true;
  std::vector<std::pair<double, double>> visited_;
};

}  // namespace tolgrasp::analysis
