#include "core/candidates.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_map>
#include <utility>

#include "core/first_contact.h"
#include "core/format.h"

namespace tolgrasp {
namespace {

double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

struct RdpOpening {
  std::vector<int> kept;  // indices into S_0, ascending (CCW order up to rotation)
  double max_deviation = 0;
};

// Reference (the implementation before issue 9: O(n) per split, O(n^2 log n) per outline).
// RDP on the polyline obtained by removing edge `edge` (v_e -> v_e+1): it runs from v_e+1
// around to v_e. Distances are to the replacing segment, not its line, so a point beyond the
// segment's ends counts with its true distance. Iterative (explicit stack): no recursion depth
// limit on 4096-vertex outlines.
RdpOpening RdpOpenReference(const std::vector<Vec2>& v, std::size_t edge, double d,
                   std::vector<std::pair<std::size_t, std::size_t>>& stack,
                   std::vector<char>& keep) {
  const std::size_t n = v.size();
  const std::size_t last = n - 1;  // polyline positions 0..last
  auto point = [&](std::size_t t) -> const Vec2& { return v[(edge + 1 + t) % n]; };
  keep.assign(n, 0);
  keep[0] = keep[last] = 1;
  stack.clear();
  stack.emplace_back(0, last);
  double max_deviation = 0;
  bool first_split = true;
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double farthest = -1;
    std::size_t at = a;
    for (std::size_t t = a + 1; t < b; ++t) {
      const double dist = PointSegmentDistance(point(t), point(a), point(b));
      if (dist > farthest) {
        farthest = dist;
        at = t;
      }
    }
    if (at == a) continue;  // no interior point
    // The first split is forced: a polygon needs a third vertex even when the whole outline
    // lies within d of the removed edge.
    if (farthest > d || first_split) {
      keep[at] = 1;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    } else {
      max_deviation = std::max(max_deviation, farthest);
    }
    first_split = false;
  }
  RdpOpening result;
  result.max_deviation = max_deviation;
  for (std::size_t t = 0; t <= last; ++t) {
    if (keep[t]) result.kept.push_back(static_cast<int>((edge + 1 + t) % n));
  }
  std::sort(result.kept.begin(), result.kept.end());
  return result;
}

// Farthest point from a segment over a range of polygon vertices, by branch and bound on a
// tree of bounding boxes over the doubled vertex sequence w[k] = v[k mod n], k < 2n (so every
// cyclic arc is one range). The distance to a segment is convex, so its maximum over a box is at
// a corner: a node whose corners are all nearer than the best so far (by a margin far above
// rounding) holds no better point and is skipped. The answer is exactly the linear scan's: the
// first position with the largest PointSegmentDistance, the same function on the same arguments.
class FarthestTree {
 public:
  explicit FarthestTree(const std::vector<Vec2>& v) : v_(v), n_(v.size()) {
    const std::size_t positions = 2 * n_;
    blocks_ = (positions + kLeaf - 1) / kLeaf;
    size_ = 1;
    while (size_ < blocks_) size_ *= 2;
    box_.assign(2 * size_, Box{});
    double scale = 0;
    for (const Vec2& p : v) scale = std::max({scale, std::abs(p.x()), std::abs(p.y())});
    margin_ = 1e-10 * scale;
    for (std::size_t b = 0; b < blocks_; ++b) {
      Box& box = box_[size_ + b];
      for (std::size_t k = b * kLeaf; k < std::min(positions, (b + 1) * kLeaf); ++k) {
        box.Add(v_[k % n_]);
      }
    }
    for (std::size_t i = size_ - 1; i >= 1; --i) box_[i] = Box::Union(box_[2 * i], box_[2 * i + 1]);
  }

  // First k in [lo, hi] maximising PointSegmentDistance(w[k], a, b); {lo, -1} if lo > hi.
  std::pair<std::size_t, double> Query(std::size_t lo, std::size_t hi, const Vec2& a,
                                       const Vec2& b) const {
    Search s{lo, hi, a, b, lo, -1.0};
    s.ab = b - a;
    const double len2 = s.ab.squaredNorm();
    s.inv_len2 = len2 > 0 ? 1 / len2 : 0.0;
    if (lo <= hi) Visit(s, 1, 0, size_);
    return {s.best_k, s.best};
  }

 private:
  static constexpr std::size_t kLeaf = 8;
  struct Box {
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
    double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
    void Add(const Vec2& p) {
      x0 = std::min(x0, p.x());
      y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x());
      y1 = std::max(y1, p.y());
    }
    static Box Union(const Box& l, const Box& r) {
      return Box{std::min(l.x0, r.x0), std::min(l.y0, r.y0), std::max(l.x1, r.x1),
                 std::max(l.y1, r.y1)};
    }
    bool Empty() const { return !(x0 <= x1); }
  };
  struct Search {
    std::size_t lo, hi;
    Vec2 a, b;
    std::size_t best_k;
    double best;
    Vec2 ab = Vec2::Zero();
    double inv_len2 = 0;
  };
  // Squared distance from p to the segment (no square root: bounds only; the margin covers
  // its rounding against PointSegmentDistance's).
  static double SquaredDistance(double px, double py, const Search& s) {
    const double rx = px - s.a.x(), ry = py - s.a.y();
    const double t = std::clamp((rx * s.ab.x() + ry * s.ab.y()) * s.inv_len2, 0.0, 1.0);
    const double dx = rx - t * s.ab.x(), dy = ry - t * s.ab.y();
    return dx * dx + dy * dy;
  }
  // Squared upper bound of the distance over the box: the largest at a corner (convexity).
  static double UpperBound2(const Box& box, const Search& s) {
    return std::max(std::max(SquaredDistance(box.x0, box.y0, s), SquaredDistance(box.x0, box.y1, s)),
                    std::max(SquaredDistance(box.x1, box.y0, s), SquaredDistance(box.x1, box.y1, s)));
  }
  // A node whose bound is below the best by more than the margin cannot hold the answer (nor
  // tie it): ub + margin < best, in squares.
  bool Prunable(double ub2, const Search& s) const {
    const double reach = s.best - margin_;
    return reach > 0 && ub2 < reach * reach;
  }
  // Node `node` covers blocks [b0, b1).
  void Visit(Search& s, std::size_t node, std::size_t b0, std::size_t b1) const {
    const std::size_t p0 = b0 * kLeaf, p1 = b1 * kLeaf;  // positions [p0, p1)
    if (p0 > s.hi || p1 <= s.lo || box_[node].Empty()) return;
    if (node >= size_) {
      for (std::size_t k = std::max(p0, s.lo); k < std::min(p1, s.hi + 1); ++k) {
        const double dist = PointSegmentDistance(v_[k % n_], s.a, s.b);
        if (dist > s.best || (dist == s.best && k < s.best_k)) {
          s.best = dist;
          s.best_k = k;
        }
      }
      return;
    }
    const std::size_t mid = (b0 + b1) / 2;
    const std::size_t l = 2 * node, r = 2 * node + 1;
    // Children outside [lo, hi] or empty are skipped before any bound is computed.
    const bool in_l = !box_[l].Empty() && b0 * kLeaf <= s.hi && mid * kLeaf > s.lo;
    const bool in_r = !box_[r].Empty() && mid * kLeaf <= s.hi && b1 * kLeaf > s.lo;
    const double ub_l = in_l ? UpperBound2(box_[l], s) : -1;
    const double ub_r = in_r ? UpperBound2(box_[r], s) : -1;
    // The more promising child first; a child that cannot reach the best (even to tie it,
    // which a lower position would win) is skipped.
    if (ub_l >= ub_r) {
      if (in_l && !Prunable(ub_l, s)) Visit(s, l, b0, mid);
      if (in_r && !Prunable(ub_r, s)) Visit(s, r, mid, b1);
    } else {
      if (in_r && !Prunable(ub_r, s)) Visit(s, r, mid, b1);
      if (in_l && !Prunable(ub_l, s)) Visit(s, l, b0, mid);
    }
  }

  const std::vector<Vec2>& v_;
  std::size_t n_, blocks_ = 0, size_ = 1;
  double margin_ = 0;
  std::vector<Box> box_;  // heap order: node i has children 2i, 2i + 1; leaves from size_
};

// RdpOpenReference with the farthest-point scans answered by a FarthestTree: identical result.
// Farthest-point answers by arc (first vertex * n + last vertex), shared by all openings: the
// arcs below the first two levels of one opening's recursion recur in its neighbours'.
using ArcMemo = std::unordered_map<std::uint64_t, std::pair<std::uint32_t, double>>;

RdpOpening RdpOpenFast(const FarthestTree& tree, const std::vector<Vec2>& v, std::size_t edge,
                       double d, std::vector<std::pair<std::size_t, std::size_t>>& stack,
                       ArcMemo& memo) {
  const std::size_t n = v.size();
  const std::size_t last = n - 1;
  const std::size_t base = edge + 1;  // doubled index of polyline position 0
  auto point = [&](std::size_t t) -> const Vec2& { return v[(base + t) % n]; };
  RdpOpening result;
  result.kept.push_back(static_cast<int>(base % n));
  result.kept.push_back(static_cast<int>((base + last) % n));
  stack.clear();
  stack.emplace_back(0, last);
  double max_deviation = 0;
  bool first_split = true;
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (a + 1 >= b) continue;  // no interior point
    // The answer depends on the arc alone (its ends and the vertices between them).
    const std::uint64_t key = static_cast<std::uint64_t>((base + a) % n) * n + (base + b) % n;
    std::size_t at;
    double farthest;
    if (const auto it = memo.find(key); it != memo.end()) {
      at = a + it->second.first;
      farthest = it->second.second;
    } else {
      const auto [k, dist] = tree.Query(base + a + 1, base + b - 1, point(a), point(b));
      at = k - base;
      farthest = dist;
      memo.emplace(key, std::make_pair(static_cast<std::uint32_t>(at - a), dist));
    }
    if (farthest > d || first_split) {
      result.kept.push_back(static_cast<int>((base + at) % n));
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    } else {
      max_deviation = std::max(max_deviation, farthest);
    }
    first_split = false;
  }
  result.max_deviation = max_deviation;
  std::sort(result.kept.begin(), result.kept.end());
  return result;
}

// Inward-normal convention: for CCW polygons LeftPerp of an edge direction points inside.
Vec2 Unit(const Vec2& a) { return a / a.norm(); }

// Rotates `a` clockwise by phi (the paper's positive sense).
Vec2 RotateClockwise(const Vec2& a, double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  return Vec2(c * a.x() + s * a.y(), -s * a.x() + c * a.y());
}

Status TooMany(std::size_t count, std::size_t limit) {
  return Status::ResourceExhausted(
      "candidates: " + std::to_string(count) +
      " reachable candidate grasps exceed the limit of " + std::to_string(limit) +
      " candidates evaluated (lower candidates.density or the number of candidates.angles)");
}

Status TooManyRawPoses(double at_least, std::size_t limit, std::size_t max_candidates) {
  return Status::ResourceExhausted(
      "candidates: " + FormatDouble(std::floor(at_least)) +
      " or more poses to examine before the reachability filter exceed the limit of " +
      std::to_string(limit) + " poses (" + std::to_string(kRawPosesPerCandidate) + " x the " +
      std::to_string(max_candidates) +
      "-candidate limit; lower candidates.density or the number of candidates.angles)");
}

}  // namespace

std::vector<double> EvenAngles(int count, double range) {
  std::vector<double> angles;
  if (count <= 0) return angles;
  if (count == 1) return {0.0};
  const int steps = count - 1;
  angles.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    // 2i - steps is an exact integer, so the middle angle is exactly 0 and the set symmetric.
    angles.push_back(range * static_cast<double>(2 * i - steps) / static_cast<double>(steps));
  }
  return angles;
}

namespace {

// The polygon RDP extension over every opening, with `open(edge, d)` computing one opening.
template <typename Open>
std::vector<int> FilterPolygonRdpWith(const Polygon& outline, double d, Open open) {
  const std::vector<Vec2>& v = outline.vertices();
  const std::size_t n = v.size();
  std::vector<int> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = static_cast<int>(i);
  // d = 0 keeps every vertex at a positive distance from its replacing segment, and a Polygon
  // has no (near-)collinear vertex left, so the filter is the identity.
  if (!(d > 0)) return all;
  std::vector<Vec2> filtered;
  std::vector<int> best = all;
  double best_deviation = std::numeric_limits<double>::infinity();
  bool have_best = false;
  for (std::size_t edge = 0; edge < n; ++edge) {
    RdpOpening opening = open(edge, d);
    if (have_best && (opening.kept.size() > best.size() ||
                      (opening.kept.size() == best.size() &&
                       !(opening.max_deviation < best_deviation)))) {
      continue;  // not better; equal results keep the lower edge index
    }
    // RDP may cut corners into a self-intersecting outline; such an S_C is no polygon and
    // would give meaningless normals, so that opening is skipped.
    filtered.clear();
    for (int i : opening.kept) filtered.push_back(v[static_cast<std::size_t>(i)]);
    if (!IsSimplePolygon(filtered) || !(SignedArea(filtered) > 0)) continue;
    best = std::move(opening.kept);
    best_deviation = opening.max_deviation;
    have_best = true;
  }
  return best;  // S_0 itself when no opening gave a simple polygon
}

}  // namespace

std::vector<int> FilterPolygonRdp(const Polygon& outline, double d) {
  const FarthestTree tree(outline.vertices());
  std::vector<std::pair<std::size_t, std::size_t>> stack;
  ArcMemo memo;
  return FilterPolygonRdpWith(outline, d, [&](std::size_t edge, double dist) {
    return RdpOpenFast(tree, outline.vertices(), edge, dist, stack, memo);
  });
}

std::vector<int> FilterPolygonRdpReference(const Polygon& outline, double d) {
  std::vector<std::pair<std::size_t, std::size_t>> stack;
  std::vector<char> keep;
  return FilterPolygonRdpWith(outline, d, [&](std::size_t edge, double dist) {
    return RdpOpenReference(outline.vertices(), edge, dist, stack, keep);
  });
}

Result<std::vector<Grasp>> GenerateCandidates(const Part& part, const CandidateParams& params,
                                              const CandidateLimits& limits) {
  if (!std::isfinite(params.filter_fraction) || !(params.filter_fraction >= 0)) {
    return Status::InvalidArgument("candidates.filter: must be finite and >= 0, got " +
                                   FormatDouble(params.filter_fraction));
  }
  if (!std::isfinite(params.density) || !(params.density > 0)) {
    return Status::InvalidArgument("candidates.density: must be finite and > 0, got " +
                                   FormatDouble(params.density));
  }
  if (params.angles.empty()) {
    return Status::InvalidArgument("candidates.angles: needs at least one approach angle");
  }
  for (std::size_t i = 0; i < params.angles.size(); ++i) {
    const double phi = params.angles[i];
    const std::string field = "candidates.angles[" + std::to_string(i) + "]";
    if (!std::isfinite(phi) || !(std::abs(phi) < std::numbers::pi / 2)) {
      return Status::InvalidArgument(field + ": must be in (-pi/2, pi/2) radians, got " +
                                     FormatDouble(phi));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (params.angles[j] == phi) {
        return Status::InvalidArgument(field + ": repeats candidates.angles[" +
                                       std::to_string(j) + "] = " + FormatDouble(phi));
      }
    }
  }

  const Polygon& outline = part.outline;
  const std::size_t n = outline.size();
  const double d_C = params.filter_fraction * outline.MaxRadius();
  const std::vector<int> s_C = FilterPolygonRdp(outline, d_C);
  const std::size_t m = s_C.size();
  auto filtered_vertex = [&](std::size_t j) -> const Vec2& {
    return outline.vertex(static_cast<std::size_t>(s_C[j % m]));
  };
  double total_length = 0;
  for (std::size_t j = 0; j < m; ++j) {
    total_length += (filtered_vertex(j + 1) - filtered_vertex(j)).norm();
  }
  const double mean_length = total_length / static_cast<double>(m);

  // Points per S_C edge, guarded against overflow before the conversion to an integer.
  std::vector<std::size_t> counts(m);
  double total_points = 0;
  const std::size_t raw_limit = limits.RawPoseLimit();
  for (std::size_t j = 0; j < m; ++j) {
    const double len = (filtered_vertex(j + 1) - filtered_vertex(j)).norm();
    const double exact = params.density * len / mean_length;
    if (!(exact <= static_cast<double>(raw_limit))) {
      return TooManyRawPoses(exact, raw_limit, limits.max_candidates);
    }
    // Halves round up; a value within kCountRoundingTolerance below a half counts as the half,
    // so a rotated or translated copy of the part (lengths off by an ulp) gets the same count.
    const double rounded = std::floor(exact * (1 + kCountRoundingTolerance) + 0.5);
    counts[j] = std::max<std::size_t>(1, static_cast<std::size_t>(rounded));
    total_points += static_cast<double>(counts[j]);
  }
  const double at_least = total_points * static_cast<double>(params.angles.size());
  if (at_least > static_cast<double>(raw_limit)) {
    return TooManyRawPoses(at_least, raw_limit, limits.max_candidates);
  }

  std::vector<Grasp> grasps;
  grasps.reserve(std::min(static_cast<std::size_t>(at_least), limits.max_candidates));
  std::size_t kept = 0;  // reachable poses, also those past the limit (for the error)
  const double reach_tolerance = kReachTolerance * outline.Diameter();
  auto reachable = [&](const Grasp& g) {
    if (!(params.reachable_width > 0)) return true;
    const FirstContact contact = FindFirstContact(outline.vertices(), g, params.reachable_width);
    return contact.kind != FirstContact::Kind::kNone &&
           std::abs(contact.travel) <= reach_tolerance;
  };
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t first = static_cast<std::size_t>(s_C[j]);
    const std::size_t stretch = (static_cast<std::size_t>(s_C[(j + 1) % m]) + n - first) % n;
    // The stretch of S_0 this S_C edge replaced: S_0 edges first, ..., first + stretch - 1.
    const std::size_t stretch_edges = stretch == 0 ? n : stretch;
    double stretch_length = 0;
    for (std::size_t e = 0; e < stretch_edges; ++e) {
      stretch_length += (outline.vertex(first + e + 1) - outline.vertex(first + e)).norm();
    }
    const Vec2 n_in = LeftPerp(Unit(filtered_vertex(j + 1) - filtered_vertex(j)));
    for (std::size_t k = 0; k < counts[j]; ++k) {
      // Cell centres: point k sits at fraction (k + 1/2) / count of the stretch's arc length.
      const double s = stretch_length * (static_cast<double>(k) + 0.5) /
                       static_cast<double>(counts[j]);
      std::size_t e = 0;
      double start = 0;
      for (; e + 1 < stretch_edges; ++e) {
        const double len = (outline.vertex(first + e + 1) - outline.vertex(first + e)).norm();
        if (s < start + len) break;
        start += len;
      }
      const Vec2& v0 = outline.vertex(first + e);
      const Vec2& v1 = outline.vertex(first + e + 1);
      const double len = (v1 - v0).norm();
      const Vec2 p_P = v0 + std::clamp((s - start) / len, 0.0, 1.0) * (v1 - v0);
      const Vec2 n_edge = LeftPerp((v1 - v0) / len);  // inward normal of the touched S_0 edge
      for (double phi : params.angles) {
        Grasp g;
        g.p_P = p_P;
        g.a_P = RotateClockwise(n_in, phi);
        g.phi = phi;
        g.edge_filtered = static_cast<int>(j);
        g.edge = static_cast<int>((first + e) % n);
        // The jaw must not enter the part beside p: jaw_dir . n_edge <= 0.
        const double tilt = LeftPerp(g.a_P).dot(n_edge);
        int sides[2] = {+1, 0};
        if (tilt > kFlushTolerance) {
          sides[0] = -1;
        } else if (tilt >= -kFlushTolerance && params.both_sides_at_zero) {
          sides[1] = -1;
        }
        for (int side : sides) {
          if (side == 0) continue;
          g.side = side;
          if (!reachable(g)) continue;
          if (++kept <= limits.max_candidates) grasps.push_back(g);
        }
      }
    }
  }
  if (kept > limits.max_candidates) return TooMany(kept, limits.max_candidates);
  return grasps;
}

}  // namespace tolgrasp
