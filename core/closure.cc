#include "core/closure.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tolgrasp {

const char* ToString(ClosureMode mode) {
  switch (mode) {
    case ClosureMode::kNone: return "none";
    case ClosureMode::kFriction: return "friction";
    case ClosureMode::kConvexVertex: return "convex_vertex";
    case ClosureMode::kSlip: return "slip";
  }
  return "unknown";
}

const char* ToString(ClosureFailure failure) {
  switch (failure) {
    case ClosureFailure::kNone: return "none";
    case ClosureFailure::kNoJawOneSupport: return "no_jaw1_support";
    case ClosureFailure::kNoJawTwoContact: return "no_jaw2_contact";
    case ClosureFailure::kSqueezedOut: return "squeezed_out";
    case ClosureFailure::kFrictionLineMissesSupport: return "friction_line_misses_support";
    case ClosureFailure::kVertexNotOpposite: return "vertex_not_opposite";
    case ClosureFailure::kVertexNotConvex: return "vertex_not_convex";
    case ClosureFailure::kSlipBlocked: return "slip_blocked";
    case ClosureFailure::kSlipEndFails: return "slip_end_fails";
    case ClosureFailure::kSteepTie: return "steep_tie";
    case ClosureFailure::kSlipTips: return "slip_tips";
  }
  return "unknown";
}

const char* ToString(JawTwoContactKind kind) {
  switch (kind) {
    case JawTwoContactKind::kNone: return "none";
    case JawTwoContactKind::kVertex: return "vertex";
    case JawTwoContactKind::kCornerOnEdge: return "corner_on_edge";
    case JawTwoContactKind::kFlushEdge: return "flush_edge";
  }
  return "unknown";
}

void ClosureGeometry::Reset(std::span<const Vec2> v_P, const AlignedJaw& jaw,
                            const Gripper& gripper) {
  const std::size_t n = v_P.size();
  v_P_ = v_P;
  o_P_ = jaw.o_P;
  u_P_ = jaw.u_P;
  n_P_ = LeftPerp(jaw.u_P);
  width_ = gripper.width;
  contact_lo_ = jaw.contact_lo - kSectionTol * width_;
  contact_hi_ = jaw.contact_hi + kSectionTol * width_;
  friction_slope_ = gripper.model == MechanicsModel::kDefault ? (1 - kFrictionMargin) * gripper.mu
                                                              : gripper.mu;
  slip_closure_ = gripper.model == MechanicsModel::kPaper;
  s_.resize(n);
  h_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 d = v_P[i] - o_P_;
    s_[i] = d.dot(u_P_);
    h_[i] = d.dot(n_P_);
  }
  // Only features that can lie in the band for a placement in the domain are kept (the right
  // end compared as s - w <= t, as in ScanAt).
  const double near_lo = domain_lo(), near_hi = domain_hi();
  near_vertices_.clear();
  edges_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (s_[i] >= near_lo && s_[i] - width_ <= near_hi) {
      near_vertices_.push_back(static_cast<int>(i));
    }
    const std::size_t j = next(i);
    const double lo = std::min(s_[i], s_[j]), hi = std::max(s_[i], s_[j]);
    if (lo < hi && hi >= near_lo && lo - width_ <= near_hi) {
      edges_.push_back({lo, hi, s_[i], h_[i], (h_[j] - h_[i]) / (s_[j] - s_[i]),
                        static_cast<int>(i)});
    }
  }
}

bool ClosureGeometry::StrictlyConvex(std::size_t i) const {
  // In the part frame, so the answer is a property of the part, not of the jaw line.
  const Vec2& v = v_P_[i];
  return Cross(v - v_P_[prev(i)], v_P_[next(i)] - v) > 0;
}

ClosureGeometry::EdgeClass ClosureGeometry::ClassOf(std::size_t i) const {
  const std::size_t j = next(i);
  const double ds = std::abs(s_[j] - s_[i]);
  const double dh = std::abs(h_[j] - h_[i]);
  if (ds == 0) return EdgeClass::kVertical;
  if (dh <= kFlushSlope * ds) return EdgeClass::kFlush;
  if (dh <= friction_slope_ * ds) return EdgeClass::kFriction;
  return EdgeClass::kSteep;
}

void ClosureGeometry::ScanAt(double t, Scan* scan) const {
  const double t_end = t + width_;
  double best = -std::numeric_limits<double>::infinity();
  int count = 0;
  const auto offer = [&](const Candidate& c) {
    if (c.h > best) {
      best = c.h;
      scan->contacts[0] = c;
      count = 1;
    } else if (c.h == best && static_cast<std::size_t>(count) < kMaxTies) {
      scan->contacts[static_cast<std::size_t>(count)] = c;
      ++count;
    }
  };
  int* top = scan->top_vertex;
  double* top_h = scan->top_vertex_h;
  top[0] = top[1] = top[2] = -1;
  for (const int vi : near_vertices_) {
    const std::size_t i = static_cast<std::size_t>(vi);
    const double si = s_[i];
    // The band [t, t + w], its right end compared as the breakpoint s_i - w is computed.
    if (si < t || si - width_ > t) continue;
    const double hi = h_[i];
    offer({JawTwoContactKind::kVertex, vi, 0, si, hi});
    if (top[2] < 0 || hi > top_h[2]) {
      int k = 2;
      while (k > 0 && (top[k - 1] < 0 || hi > top_h[k - 1])) {
        top[k] = top[k - 1];
        top_h[k] = top_h[k - 1];
        --k;
      }
      top[k] = vi;
      top_h[k] = hi;
    }
  }
  double edge_best[2] = {0, 0};
  scan->top_edge[0] = scan->top_edge[1] = -1;
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const EdgeLine& e = edges_[k];
    for (int end = 0; end < 2; ++end) {
      const double x = end == 0 ? t : t_end;
      // Strictly inside the edge, the right end compared as the breakpoints lo - w, hi - w.
      const bool inside = end == 0 ? (t > e.lo && t < e.hi)
                                   : (t > e.lo - width_ && t < e.hi - width_);
      if (inside) {
        const double h = e.h0 + e.slope * (x - e.s0);
        offer({JawTwoContactKind::kCornerOnEdge, e.index, end == 0 ? -1 : +1, x, h});
        const std::size_t ue = static_cast<std::size_t>(end);
        if (scan->top_edge[ue] < 0 || h > edge_best[ue]) {
          scan->top_edge[ue] = static_cast<int>(k);
          edge_best[ue] = h;
        }
      }
    }
  }
  scan->count = count;
}

bool ClosureGeometry::FlushOverlaps(int edge, double t) const {
  const std::size_t i = static_cast<std::size_t>(edge);
  const double a = std::min(s_[i], s_[next(i)]);
  const double b = std::max(s_[i], s_[next(i)]);
  // [a, b], C = [contact_lo, contact_hi] and the band [t, t + w] share a point iff every lower
  // end is <= every upper end; the band's right end is compared as x - w <= t (breakpoints).
  return a <= contact_hi_ && contact_lo_ <= b && a - width_ <= t && t <= b &&
         contact_lo_ - width_ <= t && t <= contact_hi_;
}

bool ClosureGeometry::BandEndOnSection(int band_end, double t) const {
  if (band_end < 0) return t >= contact_lo_ && t <= contact_hi_;
  return t >= contact_lo_ - width_ && t <= contact_hi_ - width_;
}

ClosureOutcome ClosureGeometry::Judge(const Candidate& c, double t) const {
  ClosureOutcome o;
  o.contact.kind = c.kind;
  o.contact.feature = c.feature;
  o.contact.band_end = c.band_end;
  o.contact.s = c.s;
  o.contact.h = c.h;
  o.contact.p_P = PointAt(c.s, c.h);
  if (!(c.h > kMinSqueezeHeight * width_)) {
    o.failure = ClosureFailure::kSqueezedOut;
    return o;
  }
  const std::size_t f = static_cast<std::size_t>(c.feature);
  if (c.kind == JawTwoContactKind::kVertex) {
    const std::size_t e_before = prev(f), e_after = f;
    const bool flush_before = ClassOf(e_before) == EdgeClass::kFlush;
    const bool flush_after = ClassOf(e_after) == EdgeClass::kFlush;
    if (flush_before || flush_after) {
      o.contact.kind = JawTwoContactKind::kFlushEdge;
      int closing = -1;
      if (flush_after && FlushOverlaps(static_cast<int>(e_after), t)) {
        closing = static_cast<int>(e_after);
      } else if (flush_before && FlushOverlaps(static_cast<int>(e_before), t)) {
        closing = static_cast<int>(e_before);
      }
      if (closing >= 0) {
        o.contact.feature = closing;
        o.mode = ClosureMode::kFriction;
      } else {
        o.contact.feature = static_cast<int>(flush_after ? e_after : e_before);
        o.failure = ClosureFailure::kFrictionLineMissesSupport;
      }
      return o;
    }
    if (!StrictlyConvex(f)) {
      // At a band end: jaw 2's corner rests against the adjacent edge running into the band
      // (rule 3's end at a reflex vertex): rule 1 on that edge.
      const int end = c.s == t ? -1 : (c.s - width_ == t ? +1 : 0);
      if (end != 0) {
        const std::size_t other_before = prev(f), other_after = next(f);
        const auto into_band = [&](std::size_t other) {
          return end < 0 ? s_[other] > c.s : s_[other] < c.s;
        };
        std::size_t adjacent = e_before;
        bool found = false;
        if (into_band(other_after)) {
          adjacent = e_after;
          found = true;
        } else if (into_band(other_before)) {
          found = true;
        }
        if (found && ClassOf(adjacent) == EdgeClass::kFriction) {
          o.contact.kind = JawTwoContactKind::kCornerOnEdge;
          o.contact.feature = static_cast<int>(adjacent);
          o.contact.band_end = end;
          if (BandEndOnSection(end, t)) {
            o.mode = ClosureMode::kFriction;
          } else {
            o.failure = ClosureFailure::kFrictionLineMissesSupport;
          }
          return o;
        }
      }
      o.failure = ClosureFailure::kVertexNotConvex;
      return o;
    }
    // The foot s is in the band by construction; C(t) = [max(lo, t), min(hi, t + w)].
    if (c.s >= contact_lo_ && c.s <= contact_hi_) {
      o.mode = ClosureMode::kConvexVertex;
    } else {
      o.failure = ClosureFailure::kVertexNotOpposite;
    }
    return o;
  }
  switch (ClassOf(f)) {
    case EdgeClass::kFlush:
      o.contact.kind = JawTwoContactKind::kFlushEdge;
      if (FlushOverlaps(c.feature, t)) {
        o.mode = ClosureMode::kFriction;
      } else {
        o.failure = ClosureFailure::kFrictionLineMissesSupport;
      }
      return o;
    case EdgeClass::kFriction:
      if (BandEndOnSection(c.band_end, t)) {
        o.mode = ClosureMode::kFriction;
      } else {
        o.failure = ClosureFailure::kFrictionLineMissesSupport;
      }
      return o;
    case EdgeClass::kSteep:
    case EdgeClass::kVertical:
      // Default model: the slide tips the part into an unmodelled pose (file comment).
      if (!slip_closure_) o.failure = ClosureFailure::kSlipTips;
      return o;  // else a slip candidate: mode kNone, failure kNone
  }
  return o;
}

ClosureOutcome ClosureGeometry::StaticClosureAt(double t) const {
  if (!(t >= domain_lo() && t <= domain_hi())) {
    ClosureOutcome result;
    result.failure = ClosureFailure::kNoJawOneSupport;
    return result;
  }
  Scan scan;
  ScanAt(t, &scan);
  return JudgeScan(scan, t);
}

ClosureOutcome ClosureGeometry::JudgeScan(const Scan& scan, double t) const {
  ClosureOutcome result;
  if (!(t >= domain_lo() && t <= domain_hi())) {
    result.failure = ClosureFailure::kNoJawOneSupport;
    return result;
  }
  const int count = scan.count;
  if (count == 0) {
    result.failure = ClosureFailure::kNoJawTwoContact;
    return result;
  }
  bool have_failure = false;
  for (int k = 0; k < count; ++k) {
    ClosureOutcome o = Judge(scan.contacts[static_cast<std::size_t>(k)], t);
    o.contact_count = count;
    if (o.ok()) return o;
    if (!have_failure) {
      result = o;
      have_failure = true;
    }
  }
  if (count > 1 && result.failure == ClosureFailure::kNone) {
    result.failure = ClosureFailure::kSteepTie;  // a steep corner tied with another contact
  }
  return result;
}

double ClosureGeometry::SlipTarget(const JawTwoContact& corner) const {
  const std::size_t i = static_cast<std::size_t>(corner.feature);
  const std::size_t j = next(i);
  // The lower end of the edge lies toward the band's interior: larger s for the left corner.
  if (corner.band_end < 0) return std::max(s_[i], s_[j]);
  return std::min(s_[i], s_[j]) - width_;
}

bool ClosureGeometry::SameSlipCandidate(const ClosureOutcome& a, const ClosureOutcome& b) {
  return IsSlipCandidate(a) && IsSlipCandidate(b) && a.contact.feature == b.contact.feature &&
         a.contact.band_end == b.contact.band_end;
}

ClosureOutcome ClosureGeometry::ClosureAt(double t) const {
  ClosureOutcome start = StaticClosureAt(t);
  if (!IsSlipCandidate(start)) return start;
  const double target = SlipTarget(start.contact);
  start.slip_end_t = target;
  // The domain is an interval containing t, so the slide stays in it iff its end does.
  if (!(target >= domain_lo() && target <= domain_hi())) {
    start.failure = ClosureFailure::kSlipEndFails;
    start.slip_end_failure = ClosureFailure::kNoJawOneSupport;
    return start;
  }
  const double lo = std::min(t, target), hi = std::max(t, target);
  std::vector<double>& points = slide_points_;
  points.clear();
  points.push_back(lo);
  Breakpoints(lo, hi, &points, &slide_scratch_);
  points.push_back(hi);
  // Every placement of the slide except its end must keep the same single steep corner.
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (points[k] != target && !SameSlipCandidate(start, StaticClosureAt(points[k]))) {
      start.failure = ClosureFailure::kSlipBlocked;
      return start;
    }
    if (k + 1 < points.size()) {
      const double mid = 0.5 * (points[k] + points[k + 1]);
      if (!SameSlipCandidate(start, StaticClosureAt(mid))) {
        start.failure = ClosureFailure::kSlipBlocked;
        return start;
      }
    }
  }
  const ClosureOutcome end = StaticClosureAt(target);
  start.slip_end_contact = end.contact;
  start.slip_end_mode = end.mode;
  start.slip_end_failure = end.failure;
  if (end.ok()) {
    start.mode = ClosureMode::kSlip;
  } else {
    start.failure = ClosureFailure::kSlipEndFails;
  }
  return start;
}

void ClosureGeometry::SectionBreakpoints(double a, double b, std::vector<double>* out) const {
  if (!(a < b)) return;
  const std::size_t first = out->size();
  const auto keep = [&](double x) {
    if (x > a && x < b) out->push_back(x);
  };
  for (const int vi : near_vertices_) {
    keep(s_[static_cast<std::size_t>(vi)]);
    keep(s_[static_cast<std::size_t>(vi)] - width_);
  }
  keep(contact_lo_);
  keep(contact_hi_);
  keep(contact_lo_ - width_);
  keep(contact_hi_ - width_);
  const auto begin = out->begin() + static_cast<std::ptrdiff_t>(first);
  std::sort(begin, out->end());
  out->erase(std::unique(begin, out->end()), out->end());
}

void ClosureGeometry::SubrangeCrossovers(const Scan& scan, double x, double y,
                                         std::vector<double>* out) const {
  const auto keep = [&](double tau) {
    if (tau > x && tau < y && std::isfinite(tau)) out->push_back(tau);
  };
  // Band-end edge heights as base + slope * tau in the placement tau.
  double base[2] = {0, 0}, slope[2] = {0, 0};
  for (std::size_t end = 0; end < 2; ++end) {
    if (scan.top_edge[end] < 0) continue;
    const EdgeLine& e = edges_[static_cast<std::size_t>(scan.top_edge[end])];
    const double shift = end == 0 ? 0.0 : width_;
    slope[end] = e.slope;
    base[end] = e.h0 + e.slope * (shift - e.s0);
    if (e.slope == 0) continue;
    // Highest vertex in the band other than the edge's own endpoints: an edge meets its
    // endpoint's height only at that endpoint's projection, a sub-range boundary already
    // (computing that crossover would only add a rounding-shifted copy of the boundary).
    const int e0 = e.index, e1 = static_cast<int>(next(static_cast<std::size_t>(e.index)));
    for (int k = 0; k < 3; ++k) {
      const int v = scan.top_vertex[k];
      if (v < 0) break;
      if (v == e0 || v == e1) continue;
      keep((scan.top_vertex_h[k] - base[end]) / slope[end]);
      break;
    }
  }
  if (scan.top_edge[0] >= 0 && scan.top_edge[1] >= 0 && slope[0] != slope[1]) {
    keep((base[1] - base[0]) / (slope[0] - slope[1]));
  }
}

void ClosureGeometry::Breakpoints(double a, double b, std::vector<double>* out,
                                  std::vector<double>* scratch) const {
  if (!(a < b)) return;
  scratch->clear();
  SectionBreakpoints(a, b, scratch);
  // Between consecutive section breakpoints the vertices inside the band and the edges at
  // both band ends are fixed; the highest of the three heights changes at most 3 times.
  const std::size_t first_out = out->size();
  const std::size_t m_count = scratch->size();
  Scan scan;
  for (std::size_t k = 0; k <= m_count; ++k) {
    const double x = k == 0 ? a : (*scratch)[k - 1];
    const double y = k == m_count ? b : (*scratch)[k];
    ScanAt(0.5 * (x + y), &scan);
    SubrangeCrossovers(scan, x, y, out);
  }
  out->insert(out->end(), scratch->begin(), scratch->end());
  std::sort(out->begin() + static_cast<std::ptrdiff_t>(first_out), out->end());
  out->erase(std::unique(out->begin() + static_cast<std::ptrdiff_t>(first_out), out->end()),
             out->end());
}

bool ClosureHoldsOverRange(const ClosureGeometry& geometry, double t_lo, double t_hi,
                           std::vector<ClosureSample>* samples,
                           std::vector<double>* points, std::vector<double>* scratch) {
  points->clear();
  points->push_back(t_lo);
  geometry.Breakpoints(t_lo, t_hi, points, scratch);
  if (t_hi > t_lo) points->push_back(t_hi);
  bool holds = true;
  const auto test = [&](double t) {
    const ClosureOutcome outcome = geometry.ClosureAt(t);
    if (samples != nullptr) samples->push_back({t, outcome});
    if (!outcome.ok()) holds = false;
    return outcome.ok() || samples != nullptr;  // keep going only when tracing
  };
  for (std::size_t k = 0; k < points->size(); ++k) {
    if (!test((*points)[k])) return false;
    if (k + 1 < points->size() && !test(0.5 * ((*points)[k] + (*points)[k + 1]))) return false;
  }
  return holds;
}

ClosureOutcome EvaluateClosureAt(const PerturbedPart& part, const AlignedJaw& jaw, double t,
                                 const Gripper& gripper) {
  ClosureGeometry geometry;
  geometry.Reset(part.v_P, jaw, gripper);
  return geometry.ClosureAt(t);
}

}  // namespace tolgrasp
