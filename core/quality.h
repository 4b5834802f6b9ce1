// Grasp quality Q (Section III-E, IV-B): the fraction of sampled perturbations on which
// f_gamma = 1. Samples are drawn from the tolerance distribution, so every weight is equal.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace tolgrasp {

// successes / trials; 0 when trials == 0.
double QualityEstimate(std::uint64_t successes, std::uint64_t trials);

// One-sided lower Clopper-Pearson bound at `confidence` (e.g. 0.95): the largest p such that
// P(Binomial(trials, p) >= successes) <= 1 - confidence. 0 when successes == 0; exact for
// successes == trials: (1 - confidence)^(1 / trials).
// Outside the preconditions (successes > trials, confidence not in (0, 1)) it returns 0, which
// is always a valid lower bound. Cost: one bisection to double resolution over I_p, each step a
// continued fraction of O(sqrt(trials)) terms.
double ClopperPearsonLower(std::uint64_t successes, std::uint64_t trials, double confidence);

// ClopperPearsonLower memoised by (successes, trials) for one confidence: every value is the
// direct computation's, bit for bit (computed by it on first use). A plan's candidates share a
// few trial counts (survivors share theirs; each round's eliminated share theirs), so a job of
// C candidates and N perturbations computes at most a few times N + 1 distinct bounds instead of
// C: ~0.3 us per candidate amortised at 50,000 candidates, N = 500 (docs/results.md).
// Not thread-safe; one per plan summary. Memory: 16 bytes per distinct value asked for.
class ClopperPearsonCache {
 public:
  explicit ClopperPearsonCache(double confidence) : confidence_(confidence) {}
  double Lower(std::uint64_t successes, std::uint64_t trials);
  double confidence() const { return confidence_; }
  std::size_t computed() const { return computed_; }  // direct computations so far

 private:
  double confidence_;
  // Dense per trials count: values_[k][s] for trials_[k], NaN until computed (512 KB at most
  // per count). Trial counts up to kDenseTrials get a dense table; larger ones (rare: confirmations, huge N) a sparse map.
  static constexpr std::uint64_t kDenseTrials = 1u << 16;
  std::vector<std::uint64_t> trials_;
  std::vector<std::vector<double>> values_;
  std::unordered_map<std::uint64_t, std::unordered_map<std::uint64_t, double>> sparse_;
  std::size_t last_ = 0;  // index into trials_ of the last dense lookup
  std::size_t computed_ = 0;
};

// The regularized incomplete beta function I_x(a, b) for a, b > 0, x in [0, 1] (Lentz's
// continued fraction, relative accuracy ~1e-14). Exposed for tests.
double RegularizedIncompleteBeta(double a, double b, double x);

}  // namespace tolgrasp
