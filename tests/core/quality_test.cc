#include "core/quality.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <utility>

#include <gtest/gtest.h>

namespace tolgrasp {
namespace {

// P(Binomial(n, p) >= x) by direct summation in log space (the definition, n small).
double UpperTail(int x, int n, double p) {
  double sum = 0;
  for (int i = x; i <= n; ++i) {
    sum += std::exp(std::lgamma(n + 1) - std::lgamma(i + 1) - std::lgamma(n - i + 1) +
                    i * std::log(p) + (n - i) * std::log1p(-p));
  }
  return sum;
}

TEST(QualityTest, Estimate) {
  EXPECT_EQ(QualityEstimate(0, 0), 0.0);
  EXPECT_EQ(QualityEstimate(3, 4), 0.75);
  EXPECT_EQ(QualityEstimate(10, 10), 1.0);
}

TEST(QualityTest, IncompleteBetaKnownValues) {
  EXPECT_NEAR(RegularizedIncompleteBeta(1, 1, 0.3), 0.3, 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(3, 1, 0.6), std::pow(0.6, 3), 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(7.5, 7.5, 0.5), 0.5, 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(2, 3, 0.4) + RegularizedIncompleteBeta(3, 2, 0.6), 1.0,
              1e-14);
  EXPECT_EQ(RegularizedIncompleteBeta(2, 2, 0), 0.0);
  EXPECT_EQ(RegularizedIncompleteBeta(2, 2, 1), 1.0);
}

TEST(QualityTest, ClopperPearsonSpecialCases) {
  EXPECT_EQ(ClopperPearsonLower(0, 100, 0.95), 0.0);
  EXPECT_EQ(ClopperPearsonLower(0, 0, 0.95), 0.0);
  EXPECT_NEAR(ClopperPearsonLower(10, 10, 0.95), std::pow(0.05, 0.1), 1e-15);
  EXPECT_NEAR(ClopperPearsonLower(1, 1, 0.95), 0.05, 1e-15);
  // Out of the preconditions: the trivial (always valid) bound.
  EXPECT_EQ(ClopperPearsonLower(5, 4, 0.95), 0.0);
  EXPECT_EQ(ClopperPearsonLower(5, 10, 1.0), 0.0);
  EXPECT_EQ(ClopperPearsonLower(5, 10, 0.0), 0.0);
}

TEST(QualityTest, ClopperPearsonTabulatedValues) {
  // Standard tables (e.g. one-sided 95% exact binomial bounds): x = 5 of n = 10 -> 0.2224.
  EXPECT_NEAR(ClopperPearsonLower(5, 10, 0.95), 0.2224, 5e-5);
  // x = 1: P(X >= 1) = 1 - (1 - p)^n = alpha gives p = 1 - (1 - alpha)^(1/n) in closed form.
  for (int n : {1, 2, 10, 100, 1000}) {
    EXPECT_NEAR(ClopperPearsonLower(1, static_cast<std::uint64_t>(n), 0.95),
                1 - std::pow(0.95, 1.0 / n), 1e-12)
        << n;
  }
  // Two-sided 95% interval for 50 of 100 is [0.3983, 0.6017]; its lower end is the one-sided
  // 97.5% bound.
  EXPECT_NEAR(ClopperPearsonLower(50, 100, 0.975), 0.3983, 5e-5);
}

TEST(QualityTest, ClopperPearsonSolvesItsDefinition) {
  for (int n : {3, 17, 60, 200}) {
    for (int x = 1; x < n; x += 1 + n / 7) {
      for (double confidence : {0.9, 0.95, 0.99}) {
        const double p = ClopperPearsonLower(static_cast<std::uint64_t>(x),
                                             static_cast<std::uint64_t>(n), confidence);
        ASSERT_GT(p, 0);
        ASSERT_LT(p, static_cast<double>(x) / n);
        EXPECT_NEAR(UpperTail(x, n, p), 1 - confidence, 1e-9) << x << "/" << n;
        // Never above the exact bound: the tail at p is at most alpha (up to summation error).
        EXPECT_LE(UpperTail(x, n, p), 1 - confidence + 1e-12);
      }
    }
  }
}

TEST(QualityTest, ClopperPearsonLargeSampleMatchesNormalApproximation) {
  // x = n/2, n = 1e6: lower ~ 0.5 - 1.6449 * 0.0005.
  EXPECT_NEAR(ClopperPearsonLower(500000, 1000000, 0.95), 0.5 - 1.644854 * 0.0005, 2e-6);
  // Monotone in successes.
  double previous = 0;
  for (std::uint64_t x = 0; x <= 40; ++x) {
    const double p = ClopperPearsonLower(x, 40, 0.95);
    EXPECT_GE(p, previous);
    previous = p;
  }
}


// Issue 9 section 5: ClopperPearsonCache returns the direct computation's value bit for bit, on
// the edges (0, 1, n - 1, n successes), on random (successes, trials) pairs in random order with
// repeats, for dense and sparse trial counts, and computes each distinct pair once.
TEST(QualityTest, ClopperPearsonCacheIsBitIdentical) {
  std::mt19937_64 rng(31337);
  for (const double confidence : {0.95, 0.99, 0.8}) {
    ClopperPearsonCache cache(confidence);
    for (const std::uint64_t n : {1ull, 2ull, 3ull, 20ull, 500ull, 65536ull, 65537ull, 2000000ull}) {
      for (const std::uint64_t s : {std::uint64_t{0}, std::uint64_t{1}, n - 1, n}) {
        const double direct = ClopperPearsonLower(s, n, confidence);
        EXPECT_EQ(std::bit_cast<std::uint64_t>(cache.Lower(s, n)),
                  std::bit_cast<std::uint64_t>(direct)) << s << "/" << n;
        EXPECT_EQ(std::bit_cast<std::uint64_t>(cache.Lower(s, n)),
                  std::bit_cast<std::uint64_t>(direct)) << s << "/" << n << " (cached)";
      }
    }
    // Out of the preconditions: the same 0.
    EXPECT_EQ(cache.Lower(5, 4), ClopperPearsonLower(5, 4, confidence));
    EXPECT_EQ(cache.Lower(0, 0), 0.0);
    const std::uint64_t trial_counts[] = {20, 500, 480, 100000};
    std::size_t asked_distinct = 0;
    std::set<std::pair<std::uint64_t, std::uint64_t>> seen;
    for (int i = 0; i < 4000; ++i) {
      const std::uint64_t n = trial_counts[rng() % 4];
      const std::uint64_t s = n < 1000 ? rng() % (n + 1) : rng() % 50 + n / 2;
      const double direct = ClopperPearsonLower(s, n, confidence);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(cache.Lower(s, n)),
                std::bit_cast<std::uint64_t>(direct)) << s << "/" << n;
      if (s > 0 && s < n && seen.emplace(s, n).second) ++asked_distinct;
    }
    // The edge pairs above with 0 < s < n: 1 and n - 1 for n >= 3 (n = 2: the one value 1).
    EXPECT_LE(cache.computed(), asked_distinct + 2 * 6 + 1);
    EXPECT_GE(cache.computed(), asked_distinct);
  }
}

}  // namespace
}  // namespace tolgrasp
