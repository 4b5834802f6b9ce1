#include "core/closure_intervals.h"

#include <algorithm>

namespace tolgrasp {

void ClosureIntervals::Build(const ClosureGeometry& geometry) {
  intervals_.clear();
  points_.clear();
  const double lo = geometry.domain_lo(), hi = geometry.domain_hi();
  if (!(lo <= hi)) return;
  points_.push_back(lo);
  geometry.Breakpoints(lo, hi, &points_, &scratch_);
  if (hi > lo) points_.push_back(hi);

  const std::size_t point_count = points_.size();
  const std::size_t piece_count = 2 * point_count - 1;
  pieces_.resize(piece_count);
  closes_.resize(piece_count);
  for (std::size_t j = 0; j < piece_count; ++j) {
    const std::size_t k = j / 2;
    const double t = j % 2 == 0 ? points_[k] : 0.5 * (points_[k] + points_[k + 1]);
    pieces_[j] = geometry.StaticClosureAt(t);
    closes_[j] = pieces_[j].ok() ? 1 : 0;
  }

  // Runs of pieces sharing one single steep corner (same edge, same band end).
  run_first_.resize(piece_count);
  run_last_.resize(piece_count);
  for (std::size_t j = 0; j < piece_count; ++j) {
    run_first_[j] = j > 0 && ClosureGeometry::SameSlipCandidate(pieces_[j - 1], pieces_[j])
                        ? run_first_[j - 1]
                        : static_cast<int>(j);
  }
  for (std::size_t j = piece_count; j-- > 0;) {
    run_last_[j] = j + 1 < piece_count &&
                           ClosureGeometry::SameSlipCandidate(pieces_[j], pieces_[j + 1])
                       ? run_last_[j + 1]
                       : static_cast<int>(j);
  }
  for (std::size_t j = 0; j < piece_count; ++j) {
    if (!ClosureGeometry::IsSlipCandidate(pieces_[j])) continue;
    const double target = geometry.SlipTarget(pieces_[j].contact);
    const auto it = std::lower_bound(points_.begin(), points_.end(), target);
    // A target outside the domain cannot close (C(t') empty); breakpoint values are computed
    // by the same expressions as the target, so an in-domain target is found exactly.
    if (it == points_.end() || *it != target) continue;
    const int target_piece = 2 * static_cast<int>(it - points_.begin());
    const bool reached = target_piece > static_cast<int>(j)
                             ? run_last_[j] + 1 == target_piece
                             : run_first_[j] - 1 == target_piece;
    const std::size_t tp = static_cast<std::size_t>(target_piece);
    if (reached && pieces_[tp].ok()) closes_[j] = 1;
  }

  for (std::size_t j = 0; j < piece_count; ++j) {
    if (!closes_[j]) continue;
    if (j == 0 || !closes_[j - 1]) {
      ClosureInterval interval;
      interval.lo = points_[j / 2];
      interval.lo_closed = j % 2 == 0;
      intervals_.push_back(interval);
    }
    if (j + 1 == piece_count || !closes_[j + 1]) {
      ClosureInterval& interval = intervals_.back();
      interval.hi = j % 2 == 0 ? points_[j / 2] : points_[j / 2 + 1];
      interval.hi_closed = j % 2 == 0;
    }
  }
}

bool ClosureIntervals::Contains(double t_lo, double t_hi) const {
  // The last interval starting at or before t_lo is the only one that can hold it.
  const auto it = std::upper_bound(
      intervals_.begin(), intervals_.end(), t_lo,
      [](double t, const ClosureInterval& interval) { return t < interval.lo; });
  if (it == intervals_.begin()) return false;
  const ClosureInterval& interval = *(it - 1);
  const bool lo_in = t_lo > interval.lo || (interval.lo_closed && t_lo == interval.lo);
  const bool hi_in = t_hi < interval.hi || (interval.hi_closed && t_hi == interval.hi);
  return lo_in && hi_in;
}

}  // namespace tolgrasp
