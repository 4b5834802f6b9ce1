#include "analysis/bound_search.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace tolgrasp::analysis {

BoundSearch::BoundSearch(const BoundSearchOptions& options) : options_(options) {
  if (!(options.start > 0) || !(options.cap >= options.start) ||
      !(options.relative_precision > 0 && options.relative_precision < 1) ||
      !(options.threshold > 0 && options.threshold <= 1) ||
      !(options.min_fraction > 0 && options.min_fraction < 1)) {
    throw std::invalid_argument("BoundSearch: need 0 < start <= cap, precision and min_fraction "
                                "in (0, 1), threshold in (0, 1]; got start " +
                                std::to_string(options.start) + ", cap " +
                                std::to_string(options.cap));
  }
  next_ = options.start;
}

void BoundSearch::GoUpFrom(double sigma, double q) {
  lo_ = sigma;
  q_lo_ = q;
  if (sigma >= options_.cap) {
    reached_ = false;
    hi_ = q_hi_ = 0;
    phase_ = Phase::kDone;
    return;
  }
  phase_ = Phase::kUp;
  next_ = std::min(2 * sigma, options_.cap);
}

void BoundSearch::StartBisect() {
  phase_ = Phase::kBisect;
  if (hi_ - lo_ <= options_.relative_precision * hi_) {
    // Verify at 1.25x the bound; when that is above the cap, at the cap (unless the cap is the
    // bracket's failing end already), so a pass there means "not reached" rather than a bound
    // the search could not check.
    const double verify = std::min(1.25 * lo_, options_.cap);
    if (lo_ > 0 && verify > hi_) {
      phase_ = Phase::kVerify;
      next_ = verify;
    } else {
      phase_ = Phase::kDone;
    }
    return;
  }
  next_ = 0.5 * (lo_ + hi_);
}

void BoundSearch::Feed(double q) {
  if (done()) throw std::logic_error("BoundSearch::Feed after done()");
  const double sigma = next_;
  visited_.emplace_back(sigma, q);
  const bool passes = q >= options_.threshold;
  switch (phase_) {
    case Phase::kStart:
      if (passes) {
        GoUpFrom(sigma, q);
      } else {
        hi_ = sigma, q_hi_ = q, have_hi_ = true;
        phase_ = Phase::kDown;
        next_ = 0.5 * sigma;
      }
      return;
    case Phase::kUp:
      if (passes) {
        GoUpFrom(sigma, q);
      } else {
        hi_ = sigma, q_hi_ = q, have_hi_ = true;
        StartBisect();
      }
      return;
    case Phase::kDown:
      if (passes) {
        lo_ = sigma, q_lo_ = q;
        StartBisect();
      } else {
        hi_ = sigma, q_hi_ = q;
        if (sigma <= options_.start * options_.min_fraction) {
          phase_ = Phase::kZero;
          next_ = 0;
        } else {
          next_ = 0.5 * sigma;
        }
      }
      return;
    case Phase::kZero:
      lo_ = 0, q_lo_ = q;
      attainable_ = passes;
      phase_ = Phase::kDone;
      return;
    case Phase::kBisect:
      if (passes) {
        lo_ = sigma, q_lo_ = q;
      } else {
        hi_ = sigma, q_hi_ = q;
      }
      StartBisect();
      return;
    case Phase::kVerify:
      if (passes) {
        GoUpFrom(sigma, q);  // not monotone here: the bound lies higher
      } else {
        phase_ = Phase::kDone;
      }
      return;
    case Phase::kDone:
      return;
  }
}

}  // namespace tolgrasp::analysis
