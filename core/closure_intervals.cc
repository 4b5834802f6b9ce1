#include "core/closure_intervals.h"

#include <algorithm>

namespace tolgrasp {

void ClosureIntervals::Prepare(const ClosureGeometry& geometry) {
  geometry_ = &geometry;
  intervals_valid_ = false;
  section_.clear();
  const double lo = geometry.domain_lo(), hi = geometry.domain_hi();
  if (lo <= hi) {
    section_.push_back(lo);
    geometry.SectionBreakpoints(lo, hi, &section_);
    if (hi > lo) section_.push_back(hi);
  }
  point_.assign(section_.size(), Label{});
  const std::size_t subs = section_.empty() ? 0 : section_.size() - 1;
  if (sub_.size() < subs) sub_.resize(subs);
  for (std::size_t k = 0; k < subs; ++k) sub_[k].scanned = false;
}

ClosureIntervals::Label ClosureIntervals::FromOutcome(const ClosureOutcome& o) const {
  Label label;
  label.known = true;
  label.static_ok = o.ok();
  if (o.ok()) {
    label.closes = 1;
  } else if (ClosureGeometry::IsSlipCandidate(o)) {
    label.closes = -1;
    label.slip_edge = o.contact.feature;
    label.band_end = static_cast<std::int8_t>(o.contact.band_end);
    label.slip_target = geometry_->SlipTarget(o.contact);
  } else {
    label.closes = 0;
  }
  return label;
}

ClosureIntervals::Sub& ClosureIntervals::Scanned(int k) {
  Sub& sub = sub_[static_cast<std::size_t>(k)];
  if (sub.scanned) return sub;
  const double x = section_[static_cast<std::size_t>(k)];
  const double y = section_[static_cast<std::size_t>(k) + 1];
  const double mid = 0.5 * (x + y);
  ClosureGeometry::Scan scan;
  geometry_->ScanAt(mid, &scan);
  crossovers_.clear();
  geometry_->SubrangeCrossovers(scan, x, y, &crossovers_);
  std::sort(crossovers_.begin(), crossovers_.end());
  crossovers_.erase(std::unique(crossovers_.begin(), crossovers_.end()), crossovers_.end());
  sub.crossings = static_cast<int>(std::min<std::size_t>(crossovers_.size(), kMaxCrossovers));
  for (int i = 0; i < sub.crossings; ++i) sub.cross[i] = crossovers_[static_cast<std::size_t>(i)];
  for (Label& label : sub.piece) label.known = false;
  // Without crossovers the midpoint scan already is the open piece's outcome.
  if (sub.crossings == 0) {
    sub.piece[0] = FromOutcome(geometry_->JudgeScan(scan, mid));
    ++pieces_evaluated_;
  }
  sub.scanned = true;
  return sub;
}

ClosureIntervals::Label& ClosureIntervals::At(PieceRef p) {
  if (p.j < 0) return point_[static_cast<std::size_t>(p.k)];
  return Scanned(p.k).piece[p.j];
}

ClosureIntervals::Label& ClosureIntervals::Evaluate(PieceRef p) {
  Label& label = At(p);
  if (label.known) return label;
  double t;
  if (p.j < 0) {
    t = section_[static_cast<std::size_t>(p.k)];
  } else {
    // Boundaries b_0 = section_[k], b_1..b_c = crossovers, b_c+1 = section_[k + 1]; local
    // piece j is the point b_(j+1)/2 (j odd) or the open (b_j/2, b_j/2+1) (j even).
    const Sub& sub = sub_[static_cast<std::size_t>(p.k)];
    const auto boundary = [&](int i) {
      if (i == 0) return section_[static_cast<std::size_t>(p.k)];
      if (i <= sub.crossings) return sub.cross[i - 1];
      return section_[static_cast<std::size_t>(p.k) + 1];
    };
    t = p.j % 2 == 1 ? boundary((p.j + 1) / 2)
                     : 0.5 * (boundary(p.j / 2) + boundary(p.j / 2 + 1));
  }
  label = FromOutcome(geometry_->StaticClosureAt(t));
  ++pieces_evaluated_;
  return label;
}

bool ClosureIntervals::Next(PieceRef* p) {
  if (p->j < 0) {
    if (static_cast<std::size_t>(p->k) + 1 >= section_.size()) return false;
    p->j = 0;
    return true;
  }
  if (p->j < 2 * Scanned(p->k).crossings) {
    ++p->j;
  } else {
    ++p->k;
    p->j = -1;
  }
  return true;
}

bool ClosureIntervals::Prev(PieceRef* p) {
  if (p->j < 0) {
    if (p->k == 0) return false;
    --p->k;
    p->j = 2 * Scanned(p->k).crossings;
  } else {
    --p->j;
  }
  return true;
}

bool ClosureIntervals::Locate(double t, PieceRef* p) {
  if (section_.empty() || !(t >= section_.front() && t <= section_.back())) return false;
  const auto it = std::upper_bound(section_.begin(), section_.end(), t);
  const int k = static_cast<int>(it - section_.begin()) - 1;
  if (section_[static_cast<std::size_t>(k)] == t) {
    *p = {k, -1};
    return true;
  }
  const Sub& sub = Scanned(k);
  for (int i = 0; i < sub.crossings; ++i) {
    if (t == sub.cross[i]) {
      *p = {k, 2 * i + 1};
      return true;
    }
    if (t < sub.cross[i]) {
      *p = {k, 2 * i};
      return true;
    }
  }
  *p = {k, 2 * sub.crossings};
  return true;
}

bool ClosureIntervals::Closes(PieceRef p) {
  const Label start = Evaluate(p);
  if (start.closes >= 0) return start.closes == 1;
  // Slip candidate: walk to the slide's target through pieces with the same corner.
  std::int8_t result = 0;
  run_.clear();
  run_.push_back(p);
  const auto it = std::lower_bound(section_.begin(), section_.end(), start.slip_target);
  // Section breakpoints are computed by the same expressions as the target, so an in-domain
  // target is found exactly; one outside the domain cannot close (C(t') is empty).
  if (it != section_.end() && *it == start.slip_target) {
    const int kt = static_cast<int>(it - section_.begin());
    const bool forward = kt > p.k;
    if (forward || kt < p.k || p.j >= 0) {
      PieceRef q = p;
      while (forward ? Next(&q) : Prev(&q)) {
        if (q.k == kt && q.j < 0) {
          result = Evaluate(q).static_ok ? 1 : 0;
          break;
        }
        const Label& label = Evaluate(q);
        if (label.slip_edge != start.slip_edge || label.band_end != start.band_end) break;
        run_.push_back(q);
      }
    }
  }
  for (const PieceRef& r : run_) At(r).closes = result;
  return result == 1;
}

bool ClosureIntervals::Contains(double t_lo, double t_hi) {
  PieceRef a, b;
  if (!Locate(t_lo, &a) || !Locate(t_hi, &b)) return false;
  for (PieceRef q = a;;) {
    if (!Closes(q)) return false;
    if (q.k == b.k && q.j == b.j) return true;
    if (!Next(&q)) return false;
  }
}

const std::vector<ClosureInterval>& ClosureIntervals::intervals() {
  if (intervals_valid_) return intervals_;
  intervals_.clear();
  intervals_valid_ = true;
  if (section_.empty()) return intervals_;
  bool open_run = false;
  PieceRef q{0, -1};
  do {
    // The piece's extent: [x, x] for a point, (x, y) for an open piece.
    double x, y;
    const bool is_point = q.j < 0 || q.j % 2 == 1;
    if (q.j < 0) {
      x = y = section_[static_cast<std::size_t>(q.k)];
    } else {
      const Sub& sub = Scanned(q.k);
      const auto boundary = [&](int i) {
        if (i == 0) return section_[static_cast<std::size_t>(q.k)];
        if (i <= sub.crossings) return sub.cross[i - 1];
        return section_[static_cast<std::size_t>(q.k) + 1];
      };
      if (is_point) {
        x = y = boundary((q.j + 1) / 2);
      } else {
        x = boundary(q.j / 2);
        y = boundary(q.j / 2 + 1);
      }
    }
    if (Closes(q)) {
      if (!open_run) {
        intervals_.push_back({x, y, is_point, is_point});
        open_run = true;
      } else {
        intervals_.back().hi = y;
        intervals_.back().hi_closed = is_point;
      }
    } else {
      open_run = false;
    }
  } while (Next(&q));
  return intervals_;
}

}  // namespace tolgrasp
