#include "core/push.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <span>

namespace tolgrasp {

const char* ToString(PushFailure failure) {
  switch (failure) {
    case PushFailure::kNone: return "none";
    case PushFailure::kNoContact: return "no-contact";
    case PushFailure::kComBehindContact: return "com-behind-contact";
    case PushFailure::kComOnPushLine: return "com-on-push-line";
    case PushFailure::kRotatesAway: return "rotates-away";
    case PushFailure::kSlipsAwayFromCom: return "slips-away-from-com";
    case PushFailure::kFarEndContact: return "far-end-contact";
    case PushFailure::kFirstContactSlides: return "first-contact-slides";
    case PushFailure::kComNotCovered: return "com-not-covered";
    case PushFailure::kSlipLeavesEdge: return "slip-leaves-edge";
    case PushFailure::kSlipObstructed: return "slip-obstructed";
    case PushFailure::kSlipRangeFails: return "slip-range-fails";
    case PushFailure::kSlipNotGuaranteed: return "slip-not-guaranteed";
  }
  return "unknown";
}

namespace {

// Two pivot candidates closer in angle than this (sine of the angle between them) count as a
// tie, and a tie between the aligning edge and another vertex resolves to the edge: the flush
// support then is the edge alone, a subset of the true support (edge plus the collinear
// vertex), so the coverage test can only become stricter. 1e-12 is three orders above the
// rounding of a cross product of unit-scaled vectors and far below any real angle.
constexpr double kPivotTieTol = 1e-12;

inline std::size_t Next(std::size_t i, std::size_t n) { return i + 1 == n ? 0 : i + 1; }
inline std::size_t Prev(std::size_t i, std::size_t n) { return i == 0 ? n - 1 : i - 1; }

void Fail(PushOutcome& out, PushFailure failure) {
  out.ok = false;
  out.failure = failure;
}

// M4 on a line {o + s u} (part on the left) whose support is [contact_lo, contact_hi] and on
// which jaw 1 covers [t, t + w] for every t in [t_lo, t_hi]. Fills out->jaw and the
// explanation fields, and decides.
void Cover(const PerturbedPart& part, PushOutcome& out, const Vec2& o, const Vec2& u,
                  double contact_lo, double contact_hi, double t_lo, double t_hi, double w,
                  double mu, int edge, bool slip) {
  out.jaw.o_P = o;
  out.jaw.u_P = u;
  out.jaw.contact_lo = contact_lo;
  out.jaw.contact_hi = contact_hi;
  out.jaw.t_lo = t_lo;
  out.jaw.t_hi = t_hi;
  out.jaw.edge = edge;
  out.jaw.slip = slip;
  out.slip = slip;
  const Vec2 rel = part.p_PC - o;
  out.foot_s = rel.dot(u);
  out.r = Cross(u, rel);  // = rel . LeftPerp(u)
  out.stick_lo = out.foot_s - mu * std::max(out.r, 0.0);
  out.stick_hi = out.foot_s + mu * std::max(out.r, 0.0);
  const double margin = kCoverageTol * w;
  if (!(out.r > margin)) return Fail(out, PushFailure::kComBehindContact);
  const double lo = std::max(t_hi, contact_lo);      // worst case over the range
  const double hi = std::min(t_lo + w, contact_hi);
  if (!(out.foot_s > lo + margin && out.foot_s < hi - margin)) {
    return Fail(out, slip ? PushFailure::kSlipRangeFails : PushFailure::kComNotCovered);
  }
  out.ok = true;
  out.failure = PushFailure::kNone;
}

// Jaw 1 flush on polygon edge e, covering sigma in [sig, sig + w] of the line {o + sigma s}
// (s = +-unit edge direction, o on the edge line) for every sig in [sig_lo, sig_hi].
void AlignOnEdge(const PerturbedPart& part, PushOutcome& out, std::size_t e,
                        const Vec2& o, const Vec2& s, double sig_lo, double sig_hi, double w,
                        double mu, bool slip) {
  const std::size_t n = part.v_P.size();
  const Vec2& a = part.v_P[e];
  const Vec2 edge = part.v_P[Next(e, n)] - a;
  const double len = edge.norm();
  const Vec2 u = edge / len;
  const double s_o = (o - a).dot(u);
  double t_lo, t_hi;
  if (s.dot(u) > 0) {
    t_lo = s_o + sig_lo;
    t_hi = s_o + sig_hi;
  } else {
    t_lo = s_o - sig_hi - w;
    t_hi = s_o - sig_lo - w;
  }
  out.aligned_edge = static_cast<int>(e);
  return Cover(part, out, a, u, 0.0, len, t_lo, t_hi, w, mu, static_cast<int>(e), slip);
}

// Jaw 1 resting on pivot q and a second support v2 (a vertex, or the jaw's far corner on an
// edge). The jaw extends `reach` from q towards v2 and w - reach the other way; the support
// is the segment q v2 (force balance needs the squeeze line between the two supports).
// part_left: whether the part lies left of the direction q -> v2.
void AlignOnTwoPoints(const PerturbedPart& part, PushOutcome& out, const Vec2& q,
                             const Vec2& v2, double reach, bool part_left, double w, double mu) {
  const Vec2 g = v2 - q;
  const double len = g.norm();
  const Vec2 dir = g / len;
  if (part_left) {
    return Cover(part, out, q, dir, 0.0, len, -(w - reach), -(w - reach), w, mu, -1, false);
  }
  return Cover(part, out, q, -dir, -len, 0.0, -reach, -reach, w, mu, -1, false);
}

// Result of the zero-slip pivot sweep (M3).
struct SweepHit {
  enum class Kind { kTarget, kVertex, kFarEnd } kind = Kind::kTarget;
  std::size_t feature = 0;  // kVertex: the vertex; kFarEnd: the edge met by the jaw's far end
  double x = 0, y = 0;      // the hit in the pivot frame (x along j, y along a)
};

// Relative to the part, the jaw half {q + rho j : 0 <= rho <= reach} turns about q towards
// +a. Finds what it meets first: the target direction (x_t, y_t) (the aligning edge, angle
// in (0, 90 deg)), a polygon vertex within reach, or an edge at radius `reach`. Edges
// `skip_a`, `skip_b` (those through q) and their endpoints are not candidates: they lie on
// rays from q, the target's own ray or rays turned further.
SweepHit PivotSweep(std::span<const Vec2> v, const Vec2& q, const Vec2& j, const Vec2& a,
                    double reach, double x_t, double y_t, std::size_t skip_a,
                    std::size_t skip_b, const BoundaryBoxes* boxes) {
  const std::size_t n = v.size();
  const double r2 = reach * reach;
  // Best candidate strictly before the target (by more than the tie tolerance).
  SweepHit best;
  double bx = x_t, by = y_t;
  const double t_norm2 = x_t * x_t + y_t * y_t;
  constexpr double kTie2 = kPivotTieTol * kPivotTieTol;
  const auto consider = [&](double x, double y, SweepHit::Kind kind, std::size_t feature) {
    if (!(x > 0)) return;     // turned >= 90 degrees: never before the target
    if (y < 0) y = 0;         // only rounding can put a reachable point behind the face
    // Before the target by more than the tie tolerance?
    const double c_t = Cross(Vec2(x, y), Vec2(x_t, y_t));
    if (!(c_t > 0) || !(c_t * c_t > kTie2 * (x * x + y * y) * t_norm2)) return;
    if (best.kind != SweepHit::Kind::kTarget && !(Cross(Vec2(x, y), Vec2(bx, by)) > 0)) {
      return;
    }
    best.kind = kind;
    best.feature = feature;
    best.x = bx = x;
    best.y = by = y;
  };
  // Pivot-frame coordinates (x along j, y along a) of vertex k.
  const auto to_frame = [&](std::size_t k, double* x, double* y) {
    const Vec2 rel = v[k] - q;
    *x = rel.dot(j);
    *y = rel.dot(a);
  };
  const std::size_t skip_a1 = Next(skip_a, n), skip_b1 = Next(skip_b, n);
  // Vertex i at (xa, ya), a2 = its squared distance: within reach on the x > 0 side (cheap
  // tests first; most vertices fail them).
  const auto visit_vertex = [&](std::size_t i, double xa, double ya, double a2) {
    if (xa > 0 && a2 <= r2 && a2 > 0 && i != skip_a && i != skip_b && i != skip_a1 &&
        i != skip_b1) {
      consider(xa, ya, SweepHit::Kind::kVertex, i);
    }
  };
  // Crossings of edge i (from (xa, ya) to (xb, yb)) with the circle |x - q| = reach, on the
  // x > 0 side only.
  const auto visit_edge = [&](std::size_t i, double xa, double ya, double a2, double xb,
                              double yb, double b2) {
    if ((xa > 0 || xb > 0) && i != skip_a && i != skip_b) {
      const double dx = xb - xa, dy = yb - ya;
      // Most edges lie well outside the square [-reach, reach]^2 around q and so cannot
      // meet the circle: skip them without the quadratic. The margin (1e-3 of reach plus the
      // edge's extent) is orders above the rounding of the roots below, so a crossing the
      // quadratic would report is never skipped.
      const double box = reach + 1e-3 * (reach + std::abs(dx) + std::abs(dy));
      const bool outside_box = std::min(xa, xb) > box || std::min(ya, yb) > box ||
                               std::max(ya, yb) < -box;
      if (!outside_box && (a2 > r2 || b2 > r2)) {
        const double dd = dx * dx + dy * dy;
        const double half_b = xa * dx + ya * dy;
        const double disc = half_b * half_b - dd * (a2 - r2);
        if (dd > 0 && disc >= 0) {
          const double sq = std::sqrt(disc);
          for (const double t : {(-half_b - sq) / dd, (-half_b + sq) / dd}) {
            if (t < 0 || t > 1) continue;
            consider(xa + t * dx, ya + t * dy, SweepHit::Kind::kFarEnd, i);
          }
        }
      }
    }
  };

  // With the boundary boxes: only chunks whose box may hold a feature that can pass the
  // tests above are visited, in the walk's order, so the hit is the same. An accepted vertex
  // or far-end point lies within reach of q (|x - q| <= reach), at x > 0, and -- turned less
  // than the target -- at height y < x tan(target) <= reach * min(1, y_t / x_t) above q. A
  // box failing one of these by the margin (1e-9 of the coordinates' scale, against ~1e-16
  // relative rounding) holds no such vertex and no edge with such a crossing.
  if (boxes != nullptr && x_t > 0) {
    const double y_max = reach * std::min(1.0, y_t / x_t);
    const double x_q = q.dot(j), y_q = q.dot(a);
    const double margin = 1e-9 * (boxes->scale() + std::abs(q.x()) + std::abs(q.y()) + reach);
    const auto skip = [&](const BoundaryBoxes::Box& box) {
      const double gap_x = std::max(0.0, std::abs(q.x() - box.cx) - box.hx);
      const double gap_y = std::max(0.0, std::abs(q.y() - box.cy) - box.hy);
      if (gap_x * gap_x + gap_y * gap_y > (reach + margin) * (reach + margin)) return true;
      if (box.centre(j) + box.extent(j) - x_q < -margin) return true;
      return box.centre(a) - box.extent(a) - y_q > y_max + margin;
    };
    boxes->ForEachChunk(skip, [&](std::size_t chunk) {
      double xb, yb;
      to_frame(boxes->first_edge(chunk), &xb, &yb);
      double b2 = xb * xb + yb * yb;
      for (std::size_t i = boxes->first_edge(chunk); i < boxes->end_edge(chunk); ++i) {
        const double xa = xb, ya = yb, a2 = b2;
        to_frame(Next(i, n), &xb, &yb);
        b2 = xb * xb + yb * yb;
        visit_vertex(i, xa, ya, a2);
        visit_edge(i, xa, ya, a2, xb, yb, b2);
      }
    });
    return best;
  }

  double xa, ya;
  to_frame(0, &xa, &ya);
  const double x_first = xa, y_first = ya;
  double a2 = xa * xa + ya * ya;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t i1 = i + 1 == n ? 0 : i + 1;
    double xb, yb;
    if (i1 == 0) {
      xb = x_first;
      yb = y_first;
    } else {
      to_frame(i1, &xb, &yb);
    }
    const double b2 = xb * xb + yb * yb;
    visit_vertex(i, xa, ya, a2);
    visit_edge(i, xa, ya, a2, xb, yb, b2);
    xa = xb;
    ya = yb;
    a2 = b2;
  }
  return best;
}

// M3 far-end rule: the jaw's far corner on edge e2 (jaw along g from the pivot) can push the
// part along the jaw normal without sliding iff e2 is within the friction angle of the jaw:
// |sin| <= mu |cos| of the angle between them. It then acts as a second support like a vertex.
// Rule 2c (default model): a corner pushing along a direction tilted by theta from the
// contact normal sticks only if tan(theta) < mu strictly; the paper model keeps the inclusive
// friction-cone test (|sin| <= mu |cos|) as it was.
bool FarEndCanPushNormally(std::span<const Vec2> v, std::size_t e2, const Vec2& g,
                           const Gripper& gripper) {
  const Vec2 e_dir = v[Next(e2, v.size())] - v[e2];
  const double sin_abs = std::abs(Cross(g, e_dir)), cos_abs = std::abs(g.dot(e_dir));
  if (gripper.model == MechanicsModel::kPaper) return sin_abs <= gripper.mu * cos_abs;
  return sin_abs < gripper.mu * cos_abs;
}

// Rule 2d (default model): at a two-support end of a corner pivot, jaw 1's corner q still
// pushes on the contacted edge e, now tilted by the remaining angle theta_f between the final
// jaw line g (from q towards the second support) and e (along s). With the internal force
// along the jaw line taken as zero (it is statically indeterminate, so a lower bound cannot
// count on it) each support carries its share of the push along the jaw normal, and the
// corner's share lies in e's friction cone iff tan(theta_f) < mu (strict, as 2c).
bool CornerHoldsAtTwoSupportEnd(const Vec2& g, const Vec2& s, const Gripper& gripper) {
  if (gripper.model == MechanicsModel::kPaper) return true;
  return std::abs(Cross(g, s)) < gripper.mu * std::abs(g.dot(s));
}

// Does any polygon edge meet B = {s0 <= sigma <= s_max, h_min < h <= h_top,
// (sigma - s0) sin - h cos >= 0}, in the frame (o, s, m) with m the outward normal of the
// aligning edge? (M5; Cyrus-Beck clipping of each edge against B's half-planes.)
bool Obstructed(std::span<const Vec2> v, const Vec2& o, const Vec2& s, const Vec2& m,
                double s0, double s_max, double sin_t, double cos_t, double w,
                const BoundaryBoxes* boxes) {
  const double h_min = kObstructionTol * w;
  const double h_top = w * sin_t;
  const std::size_t n = v.size();
  // Does edge i (endpoints at (sg0, h0), (sg1, h1) in the frame) meet B?
  const auto meets = [&](double sg0, double h0, double sg1, double h1) {
    // Half-planes f(P) >= 0 (f3 strict, but a boundary touch at h_min is harmless).
    const double f0[4] = {s_max - sg0, h0 - h_min, h_top - h0,
                          (sg0 - s0) * sin_t - h0 * cos_t};
    const double f1[4] = {s_max - sg1, h1 - h_min, h_top - h1,
                          (sg1 - s0) * sin_t - h1 * cos_t};
    double t_in = 0, t_out = 1;
    bool empty = false;
    for (int k = 0; k < 4 && !empty; ++k) {
      if (f0[k] < 0 && f1[k] < 0) {
        empty = true;
      } else if (f0[k] < 0) {
        t_in = std::max(t_in, f0[k] / (f0[k] - f1[k]));
      } else if (f1[k] < 0) {
        t_out = std::min(t_out, f0[k] / (f0[k] - f1[k]));
      }
    }
    return !empty && t_in <= t_out;
  };
  const auto frame = [&](std::size_t k, double* sg, double* h) {
    const Vec2 p = v[k] - o;
    *sg = p.dot(s);
    *h = p.dot(m);
  };
  if (boxes != nullptr) {
    // Only chunks whose box meets B's bounding rectangle [s0, s_max] x [h_min, h_top] (B lies
    // in it: h > h_min > 0 and f3 >= 0 give sigma > s0), by a margin of 1e-9 of the
    // coordinates' scale: an edge in a box beyond one of its sides by more than that has both
    // endpoints on the wrong side of the matching half-plane. The answer is a yes/no, so the
    // order of the edges does not matter.
    bool found = false;
    const double s_o = o.dot(s), m_o = o.dot(m);
    const double margin = 1e-9 * (boxes->scale() + std::abs(o.x()) + std::abs(o.y()) + s_max +
                                  std::abs(s0) + w);
    const auto skip = [&](const BoundaryBoxes::Box& box) {
      if (found) return true;
      const double sc = box.centre(s) - s_o, se = box.extent(s);
      const double mc = box.centre(m) - m_o, me = box.extent(m);
      return sc + se < s0 - margin || sc - se > s_max + margin || mc + me < h_min - margin ||
             mc - me > h_top + margin;
    };
    boxes->ForEachChunk(skip, [&](std::size_t chunk) {
      for (std::size_t i = boxes->first_edge(chunk); i < boxes->end_edge(chunk) && !found; ++i) {
        double sg0, h0, sg1, h1;
        frame(i, &sg0, &h0);
        frame(Next(i, n), &sg1, &h1);
        found = meets(sg0, h0, sg1, h1);
      }
    });
    return found;
  }
  double sg0, h0;
  frame(0, &sg0, &h0);
  const double sg_first = sg0, h_first = h0;
  for (std::size_t i = 0; i < n; ++i) {
    double sg1, h1;
    if (i + 1 < n) {
      frame(i + 1, &sg1, &h1);
    } else {
      sg1 = sg_first;
      h1 = h_first;
    }
    if (meets(sg0, h0, sg1, h1)) return true;
    sg0 = sg1;
    h0 = h1;
  }
  return false;
}

// M5 on aligning edge e. Frame: o on e's line (the corner q, or the pivot vertex), s the unit
// direction along e towards C's side, theta the angle between jaw and e (sin_t, cos_t > 0).
// The jaw's far-from-C end may end anywhere in [sig_lo, max(0, sigma_f - mu r)] (paper;
// default: [sig_lo, max(0, sigma_f - (1 - kSlideOvershoot) mu r)]).
void SlipOnEdge(const PerturbedPart& part, PushOutcome& out, std::size_t e,
                       const Vec2& o, const Vec2& s, double sin_t, double cos_t,
                       double sig_lo, const Gripper& gripper, const BoundaryBoxes* boxes) {
  const double w = gripper.width;
  const double mu = gripper.mu;
  const std::size_t n = part.v_P.size();
  out.slip = true;
  out.aligned_edge = static_cast<int>(e);
  const Vec2& va = part.v_P[e];
  const Vec2& vb = part.v_P[Next(e, n)];
  const Vec2 e_dir = (vb - va).normalized();
  const Vec2 n_in = LeftPerp(e_dir);
  const Vec2 rel = part.p_PC - o;
  const double r = rel.dot(n_in);
  const double sig_f = rel.dot(s);
  // Explanation in the edge's s coordinate, as AlignOnEdge would report it.
  out.r = r;
  out.foot_s = (part.p_PC - va).dot(e_dir);
  out.stick_lo = out.foot_s - mu * std::max(r, 0.0);
  out.stick_hi = out.foot_s + mu * std::max(r, 0.0);
  out.pivot_angle = std::atan2(sin_t, cos_t);
  if (!(r > kCoverageTol * w)) return Fail(out, PushFailure::kComBehindContact);
  if (!(cos_t > 0) || !(sin_t >= 0)) return Fail(out, PushFailure::kRotatesAway);
  if (!(sin_t > 0)) return Fail(out, PushFailure::kSlipNotGuaranteed);
  // The slide ends entering the sticking band (M5, the paper); in the default model it may run
  // on up to kSlideOvershoot of the band's half-width mu r into it (docs/model.md "Slide
  // overshoot": under a limit surface MuJoCo's corner kept sliding 0.11-0.16 mu r past M5's end,
  // past a vertex the closure relied on).
  const double sig_band = std::max(0.0, sig_f - mu * r);
  const double sig_hi = gripper.model == MechanicsModel::kPaper
                            ? sig_band
                            : std::max(0.0, sig_f - (1 - kSlideOvershoot) * mu * r);
  // Inside the sticking band the push line takes over the vote on the rotation sense
  // (Mason's voting theorem); it must still turn e onto the jaw at every angle <= theta:
  // offset from the foot > r tan(theta) wherever the slide may stop, i.e. at the closest stop:
  // the band's entry mu r (paper), or (1 - kSlideOvershoot) mu r (default).
  const double d_stop =
      std::min(sig_f, gripper.model == MechanicsModel::kPaper ? mu * r
                                                              : (1 - kSlideOvershoot) * mu * r);
  if (!(d_stop * cos_t > r * sin_t)) return Fail(out, PushFailure::kSlipNotGuaranteed);
  // The corner slides on e from 0 to sig_hi: e must reach that far (its end towards s), by the
  // coverage margin (a corner reaching the end within 1e-9 w may leave it: conservative).
  const double end_a = (va - o).dot(s), end_b = (vb - o).dot(s);
  if (sig_hi > std::max(end_a, end_b) - kCoverageTol * w) {
    return Fail(out, PushFailure::kSlipLeavesEdge);
  }
  if (Obstructed(part.v_P, o, s, -n_in, 0.0, sig_hi + w, sin_t, cos_t, w, boxes)) {
    return Fail(out, PushFailure::kSlipObstructed);
  }
  return AlignOnEdge(part, out, e, o, s, sig_lo, sig_hi, w, mu, /*slip=*/true);
}

void PushFlush(const PerturbedPart& part, const Grasp& grasp,
                      const FirstContact& contact, const Gripper& gripper, PushOutcome& out) {
  const std::size_t n = part.v_P.size();
  const std::size_t e = static_cast<std::size_t>(contact.edge);
  const Vec2& va = part.v_P[e];
  const Vec2 edge = part.v_P[Next(e, n)] - va;
  const double len = edge.norm();
  const Vec2 u = edge / len;
  const Vec2 corner0 = grasp.p_P + contact.travel * grasp.a_P;
  const double s0 = (corner0 - va).dot(u);
  const double sw = s0 + gripper.width * grasp.jaw_dir_P().dot(u);
  const double t = std::min(s0, sw);
  out.aligned_edge = contact.edge;
  return Cover(part, out, va, u, 0.0, len, t, t, gripper.width, gripper.mu, contact.edge,
               false);
}

void PushCornerOnEdge(const PerturbedPart& part, const Grasp& grasp,
                             const FirstContact& contact, const Gripper& gripper,
                             PushOutcome& out, const BoundaryBoxes* boxes) {
  const double w = gripper.width;
  const double mu = gripper.mu;
  const std::size_t n = part.v_P.size();
  const std::size_t e = static_cast<std::size_t>(contact.edge);
  const Vec2& q = contact.q_P;
  const Vec2& a = grasp.a_P;
  // Jaw body direction from the corner.
  const Vec2 j = contact.u > 0.5 * w ? Vec2(-grasp.jaw_dir_P()) : grasp.jaw_dir_P();
  const Vec2& va = part.v_P[e];
  const Vec2& vb = part.v_P[Next(e, n)];
  const Vec2 e_dir = (vb - va).normalized();
  const Vec2 n_in = LeftPerp(e_dir);
  const Vec2 s = e_dir.dot(j) >= 0 ? e_dir : Vec2(-e_dir);  // along e, on the jaw side
  const double sin_t = s.dot(a), cos_t = s.dot(j);
  const Vec2 rel = part.p_PC - q;
  const double r = rel.dot(n_in);
  const double d = rel.dot(s);  // foot of C from q, towards the jaw body
  out.aligned_edge = contact.edge;
  out.r = r;
  out.foot_s = (part.p_PC - va).dot(e_dir);
  out.stick_lo = out.foot_s - mu * std::max(r, 0.0);
  out.stick_hi = out.foot_s + mu * std::max(r, 0.0);
  if (!(r > kCoverageTol * w)) return Fail(out, PushFailure::kComBehindContact);
  // M1 with rule 2c: theta is the angle between the push direction a and the contact normal
  // n_e, equal to the angle between the jaw and e (sin_t, cos_t). The paper: C in the cone
  // sticks. Default: also tan(theta) < mu, else the contact may slide (limit-surface motion
  // cone, docs/model.md "Rule 2c") and the slip analysis M5 decides.
  const bool in_cone = std::abs(d) <= mu * r;
  const bool sticks =
      in_cone && (gripper.model == MechanicsModel::kPaper || sin_t < mu * cos_t);
  out.tilt_slips = in_cone && !sticks;
  if (!(d > 0)) {
    return Fail(out, sticks ? PushFailure::kRotatesAway : PushFailure::kSlipsAwayFromCom);
  }
  if (!sticks) return SlipOnEdge(part, out, e, q, s, sin_t, cos_t, 0.0, gripper, boxes);
  // Sticking: C's side of the push line decides (M2).
  if (!(rel.dot(j) > 0)) return Fail(out, PushFailure::kRotatesAway);
  const SweepHit hit =
      PivotSweep(part.v_P, q, j, a, w, cos_t, sin_t, e, e, boxes);
  const bool part_left = Cross(j, a) > 0;
  switch (hit.kind) {
    case SweepHit::Kind::kTarget: {
      out.pivot_angle = std::atan2(sin_t, cos_t);
      if (gripper.model == MechanicsModel::kPaper) {
        return AlignOnEdge(part, out, e, q, s, 0.0, 0.0, w, mu, false);
      }
      // Default: the sticking corner may still slide up to kStickSlide r theta towards the foot
      // of C (docs/model.md "Sticking slide"); a slide reaching the foot fails coverage (M4).
      // Everything the jaw passes on the way lies in M5's quadrilateral for that slide.
      // >= 0: a pivot of -0 (rounding inside the flush tolerance) must keep t_lo <= t_hi.
      const double slide = std::max(0.0, kStickSlide * r * out.pivot_angle);
      if (Obstructed(part.v_P, q, s, -n_in, 0.0, slide + w, sin_t, cos_t, w, boxes)) {
        return Fail(out, PushFailure::kSlipObstructed);
      }
      return AlignOnEdge(part, out, e, q, s, 0.0, slide, w, mu, false);
    }
    case SweepHit::Kind::kVertex:
    case SweepHit::Kind::kFarEnd: {
      out.pivot_angle = std::atan2(hit.y, hit.x);
      out.aligned_edge = -1;
      const Vec2 p2 = hit.kind == SweepHit::Kind::kVertex ? part.v_P[hit.feature]
                                                          : q + hit.x * j + hit.y * a;
      // Remaining tilt between the final jaw line and e (rule 2d; explanation field).
      const Vec2 g(hit.x * j + hit.y * a);
      out.end_tilt = std::atan2(std::abs(Cross(g, s)), std::abs(g.dot(s)));
      if (hit.kind == SweepHit::Kind::kVertex) {
        out.second_vertex = static_cast<int>(hit.feature);
      } else {
        out.far_end_edge = static_cast<int>(hit.feature);
        if (!FarEndCanPushNormally(part.v_P, hit.feature, p2 - q, gripper)) {
          return Fail(out, PushFailure::kFarEndContact);
        }
      }
      if (!CornerHoldsAtTwoSupportEnd(g, s, gripper)) {
        return Fail(out, PushFailure::kFirstContactSlides);
      }
      return AlignOnTwoPoints(part, out, q, p2, w, part_left, w, mu);
    }
  }
  return Fail(out, PushFailure::kRotatesAway);
}

void PushVertexOnFace(const PerturbedPart& part, const Grasp& grasp,
                             const FirstContact& contact, const Gripper& gripper,
                             PushOutcome& out, const BoundaryBoxes* boxes) {
  const double w = gripper.width;
  const double mu = gripper.mu;
  const std::size_t n = part.v_P.size();
  const std::size_t i = static_cast<std::size_t>(contact.vertex);
  const Vec2& q = part.v_P[i];
  const Vec2& a = grasp.a_P;
  const Vec2 d_P = grasp.jaw_dir_P();
  const Vec2 rel = part.p_PC - q;
  const double h = rel.dot(a);
  const double l = rel.dot(d_P);
  if (!(h > kCoverageTol * w)) return Fail(out, PushFailure::kComBehindContact);
  if (l == 0) return Fail(out, PushFailure::kComOnPushLine);
  const Vec2 j = l > 0 ? d_P : Vec2(-d_P);
  const double reach = l > 0 ? w - contact.u : contact.u;
  if (!(reach > kCoverageTol * w)) return Fail(out, PushFailure::kRotatesAway);
  // The adjacent edge on C's side that the pivot brings down first.
  const std::size_t ip = Prev(i, n), in = Next(i, n);
  const Vec2 to_prev = part.v_P[ip] - q, to_next = part.v_P[in] - q;
  const double xp = to_prev.dot(j), yp = to_prev.dot(a);
  const double xn = to_next.dot(j), yn = to_next.dot(a);
  bool use_next;
  if (xn > 0 && xp > 0) {
    use_next = Cross(Vec2(xn, yn), Vec2(xp, yp)) > 0;  // next turned less than prev
  } else if (xn > 0) {
    use_next = true;
  } else if (xp > 0) {
    use_next = false;
  } else {
    return Fail(out, PushFailure::kRotatesAway);
  }
  const std::size_t e_c = use_next ? i : ip;  // edge index
  const Vec2 s = (use_next ? to_next : to_prev).normalized();
  const double sin_t = std::max(0.0, s.dot(a)), cos_t = s.dot(j);
  out.aligned_edge = static_cast<int>(e_c);
  const double sig_lo = -(w - reach);
  const bool sticks = std::abs(l) <= mu * h;
  if (!sticks) return SlipOnEdge(part, out, e_c, q, s, sin_t, cos_t, sig_lo, gripper, boxes);

  const SweepHit hit = PivotSweep(part.v_P, q, j, a, reach, cos_t, sin_t, ip, i, boxes);
  const bool part_left = Cross(j, a) > 0;
  // Pivot exact only if C is still in the cone about the final jaw normal (M3).
  Vec2 u_final = Vec2::Zero();
  switch (hit.kind) {
    case SweepHit::Kind::kTarget: {
      const Vec2 e_dir = (part.v_P[Next(e_c, n)] - part.v_P[e_c]).normalized();
      u_final = e_dir;
      break;
    }
    case SweepHit::Kind::kVertex:
    case SweepHit::Kind::kFarEnd: {
      const Vec2 g = Vec2(hit.x * j + hit.y * a).normalized();
      u_final = part_left ? g : Vec2(-g);
      break;
    }
  }
  const double l_f = rel.dot(u_final), h_f = Cross(u_final, rel);
  if (!(std::abs(l_f) <= mu * h_f)) {
    return SlipOnEdge(part, out, e_c, q, s, sin_t, cos_t, sig_lo, gripper, boxes);
  }
  if (hit.kind == SweepHit::Kind::kTarget) {
    out.pivot_angle = std::atan2(sin_t, cos_t);
    return AlignOnEdge(part, out, e_c, q, s, sig_lo, sig_lo, w, mu, false);
  }
  out.pivot_angle = std::atan2(hit.y, hit.x);
  out.aligned_edge = -1;
  if (hit.kind == SweepHit::Kind::kFarEnd) {
    out.far_end_edge = static_cast<int>(hit.feature);
    const Vec2 p2 = q + hit.x * j + hit.y * a;
    if (!FarEndCanPushNormally(part.v_P, hit.feature, p2 - q, gripper)) {
      return Fail(out, PushFailure::kFarEndContact);
    }
    return AlignOnTwoPoints(part, out, q, p2, reach, part_left, w, mu);
  }
  out.second_vertex = static_cast<int>(hit.feature);
  return AlignOnTwoPoints(part, out, q, part.v_P[hit.feature], reach, part_left, w, mu);
}

}  // namespace

PushOutcome Push(const PerturbedPart& part, const Grasp& grasp, const FirstContact& contact,
                 const Gripper& gripper, const BoundaryBoxes* boxes) {
  PushOutcome out;
  switch (contact.kind) {
    case FirstContact::Kind::kNone:
      Fail(out, PushFailure::kNoContact);
      return out;
    case FirstContact::Kind::kFlush:
      PushFlush(part, grasp, contact, gripper, out);
      return out;
    case FirstContact::Kind::kCornerOnEdge:
      PushCornerOnEdge(part, grasp, contact, gripper, out, boxes);
      return out;
    case FirstContact::Kind::kVertexOnFace:
      PushVertexOnFace(part, grasp, contact, gripper, out, boxes);
      return out;
  }
  Fail(out, PushFailure::kNoContact);
  return out;
}

}  // namespace tolgrasp
