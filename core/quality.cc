#include "core/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tolgrasp {
namespace {

// Lentz's continued fraction for the incomplete beta function (Numerical Recipes 6.4):
// I_x(a, b) = x^a (1-x)^b / (a B(a, b)) * cf(a, b, x), converging fast for x < (a+1)/(a+b+2).
double BetaContinuedFraction(double a, double b, double x) {
  // Smallest magnitude a Lentz denominator may take before it is nudged off zero.
  constexpr double kTiny = 1e-300;
  // Relative change of the convergent at which the fraction has converged. Rounding makes the
  // last factors wobble by a few ulps around 1, so a bound of a few eps may never be met;
  // 1e-14 is reached reliably and is the accuracy promised in quality.h.
  constexpr double kConverged = 1e-14;
  // The fraction needs O(sqrt(max(a, b))) terms; the margin covers the constant.
  const int max_terms = 200 + static_cast<int>(20 * std::sqrt(std::max(a, b)));
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1;
  double d = 1 - qab * x / qap;
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= max_terms; ++m) {
    const double md = m, m2 = 2.0 * m;
    double aa = md * (b - md) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + md) * (qab + md) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < kConverged) break;
  }
  return h;
}

}  // namespace

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(x > 0)) return 0;
  if (!(x < 1)) return 1;
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                           a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  if (x < (a + 1) / (a + b + 2)) return front * BetaContinuedFraction(a, b, x) / a;
  return 1 - front * BetaContinuedFraction(b, a, 1 - x) / b;
}

double QualityEstimate(std::uint64_t successes, std::uint64_t trials) {
  if (trials == 0) return 0;
  return static_cast<double>(successes) / static_cast<double>(trials);
}

double ClopperPearsonLower(std::uint64_t successes, std::uint64_t trials, double confidence) {
  // Outside the preconditions 0 is returned: always a valid (if useless) lower bound.
  if (successes == 0 || trials == 0 || successes > trials || !(confidence > 0) ||
      !(confidence < 1)) {
    return 0;
  }
  const double alpha = 1 - confidence;
  const double n = static_cast<double>(trials);
  if (successes == trials) return std::pow(alpha, 1 / n);
  // P(Binomial(n, p) >= x) = I_p(x, n - x + 1), increasing in p: bisect for the p where it
  // equals alpha, returning the lower end so the bound never exceeds the exact one by rounding.
  const double a = static_cast<double>(successes);
  const double b = n - a + 1;
  double lo = 0, hi = 1;
  for (int i = 0; i < 2000; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;  // interval at double resolution
    if (RegularizedIncompleteBeta(a, b, mid) < alpha) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

double ClopperPearsonCache::Lower(std::uint64_t successes, std::uint64_t trials) {
  // The cases the direct computation answers without a bisection cost nothing to recompute.
  if (successes == 0 || trials == 0 || successes >= trials) {
    return ClopperPearsonLower(successes, trials, confidence_);
  }
  if (trials <= kDenseTrials) {
    std::size_t k = last_;
    if (k >= trials_.size() || trials_[k] != trials) {
      k = 0;
      while (k < trials_.size() && trials_[k] != trials) ++k;
    }
    last_ = k;
    if (k == trials_.size()) {
      trials_.push_back(trials);
      values_.emplace_back(static_cast<std::size_t>(trials) + 1,
                           std::numeric_limits<double>::quiet_NaN());
    }
    double& value = values_[k][static_cast<std::size_t>(successes)];
    if (std::isnan(value)) {
      value = ClopperPearsonLower(successes, trials, confidence_);
      ++computed_;
    }
    return value;
  }
  auto& row = sparse_[trials];
  const auto it = row.find(successes);
  if (it != row.end()) return it->second;
  ++computed_;
  return row.emplace(successes, ClopperPearsonLower(successes, trials, confidence_)).first->second;
}

}  // namespace tolgrasp
