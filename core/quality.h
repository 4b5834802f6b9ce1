// Grasp quality Q (Section III-E, IV-B): the fraction of sampled perturbations on which
// f_gamma = 1. Samples are drawn from the tolerance distribution, so every weight is equal.
#pragma once

#include <cstdint>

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

// The regularized incomplete beta function I_x(a, b) for a, b > 0, x in [0, 1] (Lentz's
// continued fraction, relative accuracy ~1e-14). Exposed for tests.
double RegularizedIncompleteBeta(double a, double b, double x);

}  // namespace tolgrasp
