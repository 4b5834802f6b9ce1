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
double ClopperPearsonLower(std::uint64_t successes, std::uint64_t trials, double confidence);

}  // namespace tolgrasp
