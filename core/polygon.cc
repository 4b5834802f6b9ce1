#include "core/polygon.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "core/format.h"

namespace tolgrasp {
namespace {

// ---- Exact orientation (Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast
// Robust Geometric Predicates", 1997): a filtered float evaluation, and when its error bound
// cannot certify the sign, the exact determinant as a nonoverlapping expansion.

// Half an ulp of 1.0: the relative rounding error of one IEEE double operation.
constexpr double kEpsilon = 0x1p-53;
// Shewchuk's stage-A error bound for orient2d: |det - computed| <= this * (|l| + |r|).
constexpr double kCcwErrorBound = (3.0 + 16.0 * kEpsilon) * kEpsilon;

inline void TwoSum(double a, double b, double& x, double& y) {
  x = a + b;
  const double b_virtual = x - a;
  const double a_virtual = x - b_virtual;
  y = (a - a_virtual) + (b - b_virtual);
}

inline void TwoDiff(double a, double b, double& x, double& y) {
  x = a - b;
  const double b_virtual = a - x;
  const double a_virtual = x + b_virtual;
  y = (a - a_virtual) + (b_virtual - b);
}

inline void TwoProduct(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);  // exact: fma rounds once, and a*b - x is representable
}

// h = e + b for a nonoverlapping expansion e (in place allowed), dropping zero components.
inline int GrowExpansion(int e_len, double* e, double b) {
  double q = b;
  int h_len = 0;
  for (int i = 0; i < e_len; ++i) {
    double q_new = 0, h = 0;
    TwoSum(q, e[i], q_new, h);
    q = q_new;
    if (h != 0.0) e[h_len++] = h;
  }
  if (q != 0.0 || h_len == 0) e[h_len++] = q;
  return h_len;
}

int OrientationExact(const Vec2& a, const Vec2& b, const Vec2& c) {
  double acx = 0, acx_t = 0, bcx = 0, bcx_t = 0, acy = 0, acy_t = 0, bcy = 0, bcy_t = 0;
  TwoDiff(a.x(), c.x(), acx, acx_t);
  TwoDiff(b.x(), c.x(), bcx, bcx_t);
  TwoDiff(a.y(), c.y(), acy, acy_t);
  TwoDiff(b.y(), c.y(), bcy, bcy_t);
  const double left[2] = {acx, acx_t}, right_y[2] = {bcy, bcy_t};
  const double up[2] = {acy, acy_t}, right_x[2] = {bcx, bcx_t};
  double expansion[16];
  int length = 0;
  for (double l : left) {
    for (double r : right_y) {
      double x = 0, y = 0;
      TwoProduct(l, r, x, y);
      length = GrowExpansion(length, expansion, y);
      length = GrowExpansion(length, expansion, x);
    }
  }
  for (double l : up) {
    for (double r : right_x) {
      double x = 0, y = 0;
      TwoProduct(-l, r, x, y);
      length = GrowExpansion(length, expansion, y);
      length = GrowExpansion(length, expansion, x);
    }
  }
  // The largest-magnitude component (the last) carries the sign of the exact sum.
  const double top = expansion[length - 1];
  return (top > 0) - (top < 0);
}

// Closed bounding boxes overlap.
inline bool BoxesOverlap(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  return std::max(std::min(a.x(), b.x()), std::min(c.x(), d.x())) <=
             std::min(std::max(a.x(), b.x()), std::max(c.x(), d.x())) &&
         std::max(std::min(a.y(), b.y()), std::min(c.y(), d.y())) <=
             std::min(std::max(a.y(), b.y()), std::max(c.y(), d.y()));
}

// q collinear with segment ab (checked by the caller) lies within it.
inline bool WithinBox(const Vec2& a, const Vec2& b, const Vec2& q) {
  return std::min(a.x(), b.x()) <= q.x() && q.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= q.y() && q.y() <= std::max(a.y(), b.y());
}

// Closed segments ab and cd share at least one point.
bool SegmentsTouch(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  if (!BoxesOverlap(a, b, c, d)) return false;
  const int o1 = Orientation(a, b, c), o2 = Orientation(a, b, d);
  const int o3 = Orientation(c, d, a), o4 = Orientation(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && WithinBox(a, b, c)) || (o2 == 0 && WithinBox(a, b, d)) ||
         (o3 == 0 && WithinBox(c, d, a)) || (o4 == 0 && WithinBox(c, d, b));
}

// Adjacent edges a->b and b->c overlap beyond their shared vertex b: collinear and folding back.
inline bool FoldsBack(const Vec2& a, const Vec2& b, const Vec2& c) {
  return Orientation(a, b, c) == 0 && (b - a).dot(c - b) < 0;
}

// Non-adjacent edges i < j (edge k is v_k -> v_{k+1}).
inline bool NonAdjacent(std::size_t i, std::size_t j, std::size_t n) {
  return j > i + 1 && !(i == 0 && j == n - 1);
}

SimplicityDefect LocalDefects(std::span<const Vec2> v) {
  const std::size_t n = v.size();
  SimplicityDefect defect;
  if (n < 3) {
    defect.kind = SimplicityDefect::Kind::kTooFewVertices;
    return defect;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (v[i] == v[(i + 1) % n]) {
      defect.kind = SimplicityDefect::Kind::kZeroLengthEdge;
      defect.edge_a = i;
      return defect;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (FoldsBack(v[i], v[(i + 1) % n], v[(i + 2) % n])) {
      defect.kind = SimplicityDefect::Kind::kOverlap;
      defect.edge_a = i;
      defect.edge_b = (i + 1) % n;
      return defect;
    }
  }
  return defect;
}

SimplicityDefect CrossingSmall(std::span<const Vec2> v) {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i + 2 < n; ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[i + 1];
    for (std::size_t j = i + 2; j < n; ++j) {
      if (!NonAdjacent(i, j, n)) continue;
      if (SegmentsTouch(a, b, v[j], v[(j + 1) % n])) {
        return {SimplicityDefect::Kind::kCross, i, j};
      }
    }
  }
  return {};
}

// Sweep over edges sorted by their smallest x: only pairs whose x-extents overlap are tested.
// Among the touching pairs, reports the lexicographically smallest (i, j) so the message does
// not depend on the sort.
SimplicityDefect CrossingSweep(std::span<const Vec2> v) {
  const std::size_t n = v.size();
  auto x_lo = [&](std::size_t e) { return std::min(v[e].x(), v[(e + 1) % n].x()); };
  auto x_hi = [&](std::size_t e) { return std::max(v[e].x(), v[(e + 1) % n].x()); };
  // Per-thread scratch: perturbations of large parts hit this on every sample, and keeping
  // the storage makes the steady state allocation-free here too.
  thread_local std::vector<std::size_t> order;
  order.resize(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double xa = x_lo(a), xb = x_lo(b);
    return xa < xb || (xa == xb && a < b);
  });
  SimplicityDefect best;
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t e = order[s];
    const double hi = x_hi(e);
    for (std::size_t t = s + 1; t < n && x_lo(order[t]) <= hi; ++t) {
      const std::size_t i = std::min(e, order[t]), j = std::max(e, order[t]);
      if (!NonAdjacent(i, j, n)) continue;
      if (SegmentsTouch(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n])) {
        if (best.kind == SimplicityDefect::Kind::kNone || i < best.edge_a ||
            (i == best.edge_a && j < best.edge_b)) {
          best = {SimplicityDefect::Kind::kCross, i, j};
        }
      }
    }
  }
  return best;
}

std::string EdgeName(std::size_t edge, const std::vector<int>& input_index) {
  const std::size_t n = input_index.size();
  return std::to_string(input_index[edge]) + "-" + std::to_string(input_index[(edge + 1) % n]);
}

double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

}  // namespace

int Orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double det_left = (a.x() - c.x()) * (b.y() - c.y());
  const double det_right = (a.y() - c.y()) * (b.x() - c.x());
  const double det = det_left - det_right;
  double det_sum = 0;
  if (det_left > 0) {
    if (det_right <= 0) return (det > 0) - (det < 0);
    det_sum = det_left + det_right;
  } else if (det_left < 0) {
    if (det_right >= 0) return (det > 0) - (det < 0);
    det_sum = -det_left - det_right;
  } else {
    return (det > 0) - (det < 0);
  }
  const double bound = kCcwErrorBound * det_sum;
  if (det >= bound || -det >= bound) return (det > 0) - (det < 0);
  return OrientationExact(a, b, c);
}

double SignedArea(std::span<const Vec2> v) {
  const std::size_t n = v.size();
  if (n < 3) return 0;
  // Relative to v_0 to limit cancellation for parts far from the origin.
  double twice = 0;
  for (std::size_t i = 1; i + 1 < n; ++i) twice += Cross(v[i] - v[0], v[i + 1] - v[0]);
  return 0.5 * twice;
}

Vec2 AreaCentroid(std::span<const Vec2> v) {
  const std::size_t n = v.size();
  double twice_area = 0;
  Vec2 sum = Vec2::Zero();
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2 a = v[i] - v[0], b = v[i + 1] - v[0];
    const double w = Cross(a, b);
    twice_area += w;
    sum += w * (a + b);
  }
  return v[0] + sum / (3.0 * twice_area);
}

SimplicityDefect FindSimplicityDefect(std::span<const Vec2> v) {
  SimplicityDefect local = LocalDefects(v);
  if (local.kind != SimplicityDefect::Kind::kNone) return local;
  return v.size() <= kSimpleCheckSmallN ? CrossingSmall(v) : CrossingSweep(v);
}

bool IsSimplePolygon(std::span<const Vec2> v) {
  return FindSimplicityDefect(v).kind == SimplicityDefect::Kind::kNone;
}

std::vector<Vec2> ConvexHull(std::span<const Vec2> points) {
  std::vector<Vec2> sorted(points.begin(), points.end());
  std::sort(sorted.begin(), sorted.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  if (sorted.size() < 3) return sorted;
  // Andrew's monotone chain; popping on Orientation <= 0 drops collinear points.
  std::vector<Vec2> hull(2 * sorted.size());
  std::size_t k = 0;
  for (const Vec2& p : sorted) {
    while (k >= 2 && Orientation(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = sorted.size() - 1; i-- > 0;) {
    const Vec2& p = sorted[i];
    while (k >= lower && Orientation(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

bool InsideConvex(std::span<const Vec2> hull, const Vec2& p) {
  const std::size_t n = hull.size();
  if (n == 0) return false;
  if (n == 1) return hull[0] == p;
  if (n == 2) return Orientation(hull[0], hull[1], p) == 0 && WithinBox(hull[0], hull[1], p);
  for (std::size_t i = 0; i < n; ++i) {
    if (Orientation(hull[i], hull[(i + 1) % n], p) < 0) return false;
  }
  return true;
}

bool InsideConvexHull(std::span<const Vec2> points, const Vec2& p) {
  // Maintain the smallest cone [lo, hi] (counter-clockwise, angle < pi) at p containing the
  // directions to all points seen so far; p is in the hull iff the cone ever reaches pi.
  if (points.empty()) return false;
  if (points[0] == p) return true;
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Vec2& q = points[i];
    if (q == p) return true;
    const int o_lo = Orientation(p, points[lo], q);  // > 0: q counter-clockwise of lo
    const int o_hi = Orientation(p, points[hi], q);
    const bool opposite_lo = o_lo == 0 && (points[lo] - p).dot(q - p) < 0;
    const bool opposite_hi = o_hi == 0 && (points[hi] - p).dot(q - p) < 0;
    if (o_lo >= 0 && o_hi <= 0 && !opposite_lo && !opposite_hi) continue;  // inside the cone
    if (o_hi > 0 && o_lo > 0) {
      hi = i;
    } else if (o_lo < 0 && o_hi < 0) {
      lo = i;
    } else {
      return true;  // the directions span at least a half-plane
    }
  }
  return false;
}

bool ClosesOnItself(std::span<const Vec2> v) {
  if (v.size() < 2) return false;
  Vec2 lo = v[0], hi = v[0];
  for (const Vec2& p : v) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return false;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (v.back() - v.front()).norm() <= kClosingDuplicateTolerance * (hi - lo).norm();
}

double Polygon::Area() const { return SignedArea(v_P_); }
Vec2 Polygon::Centroid() const { return AreaCentroid(v_P_); }

double Polygon::MaxRadius() const {
  const Vec2 c = Centroid();
  double r = 0;
  for (const Vec2& v : v_P_) r = std::max(r, (v - c).norm());
  return r;
}

double Polygon::Diameter() const {
  // The farthest pair of vertices are hull vertices; the hull is usually small.
  const std::vector<Vec2> hull = ConvexHull(v_P_);
  double d2 = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    for (std::size_t j = i + 1; j < hull.size(); ++j) {
      d2 = std::max(d2, (hull[i] - hull[j]).squaredNorm());
    }
  }
  return std::sqrt(d2);
}

double Polygon::Perimeter() const {
  double p = 0;
  for (std::size_t i = 0; i < v_P_.size(); ++i) p += (vertex(i + 1) - vertex(i)).norm();
  return p;
}

Result<Polygon> Polygon::Make(std::vector<Vec2> vertices, std::string_view field_view,
                              const PolygonLimits& limits, std::vector<int>* kept) {
  const std::string field(field_view);
  const std::size_t n = vertices.size();
  if (n < 3) {
    return Status::InvalidArgument(field + ": a polygon needs at least 3 vertices, got " +
                                   std::to_string(n));
  }
  if (n > limits.max_vertices) {
    return Status::ResourceExhausted(field + ": " + std::to_string(n) +
                                     " vertices exceed the limit of " +
                                     std::to_string(limits.max_vertices));
  }
  auto at = [&](std::size_t i) { return field + "[" + std::to_string(i) + "]"; };
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& v = vertices[i];
    if (!std::isfinite(v.x()) || !std::isfinite(v.y())) {
      return Status::InvalidArgument(at(i) + ": not finite: " + FormatPoint(v));
    }
    if (std::abs(v.x()) > limits.max_abs_coordinate ||
        std::abs(v.y()) > limits.max_abs_coordinate) {
      return Status::InvalidArgument(at(i) + ": " + FormatPoint(v) +
                                     " exceeds the coordinate limit of " +
                                     FormatDouble(limits.max_abs_coordinate) + " in magnitude");
    }
  }
  {
    // Repeated vertices anywhere in the list, not only consecutive ones.
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const Vec2 &va = vertices[a], &vb = vertices[b];
      if (va.x() != vb.x()) return va.x() < vb.x();
      if (va.y() != vb.y()) return va.y() < vb.y();
      return a < b;
    });
    std::size_t worst_second = n, worst_first = n;
    for (std::size_t s = 1; s < n; ++s) {
      if (vertices[order[s]] == vertices[order[s - 1]]) {
        // Report the repeat with the smallest later index, naming its first occurrence.
        std::size_t first = order[s - 1];
        std::size_t s0 = s - 1;
        while (s0 > 0 && vertices[order[s0 - 1]] == vertices[order[s]]) first = order[--s0];
        if (order[s] < worst_second) {
          worst_second = order[s];
          worst_first = first;
        }
      }
    }
    if (worst_second < n) {
      return Status::InvalidArgument(at(worst_second) + ": repeats vertex " +
                                     std::to_string(worst_first) + " at " +
                                     FormatPoint(vertices[worst_second]));
    }
  }
  std::vector<int> index(n);
  std::iota(index.begin(), index.end(), 0);
  auto simplicity_error = [&](const SimplicityDefect& d, const std::vector<Vec2>& v,
                              const char* what) -> Status {
    switch (d.kind) {
      case SimplicityDefect::Kind::kOverlap:
        return Status::InvalidArgument(field + ": " + what + ": edge " +
                                       EdgeName(d.edge_b, index) + " folds back over edge " +
                                       EdgeName(d.edge_a, index) + " at " +
                                       FormatPoint(v[d.edge_b]));
      case SimplicityDefect::Kind::kCross:
        return Status::InvalidArgument(field + ": " + what + ": edge " +
                                       EdgeName(d.edge_a, index) + " crosses edge " +
                                       EdgeName(d.edge_b, index));
      case SimplicityDefect::Kind::kZeroLengthEdge:
        return Status::InvalidArgument(field + ": " + what + ": edge " +
                                       EdgeName(d.edge_a, index) + " has zero length");
      case SimplicityDefect::Kind::kTooFewVertices:
        return Status::InvalidArgument(field + ": " + what + ": fewer than 3 vertices remain");
      case SimplicityDefect::Kind::kNone:
        break;
    }
    return Status::Ok();
  };
  if (Status s = simplicity_error(FindSimplicityDefect(vertices), vertices, "self-intersecting");
      !s.ok()) {
    return s;
  }
  const double area = SignedArea(vertices);
  if (!(area != 0)) return Status::InvalidArgument(field + ": polygon has zero area");
  if (area < 0) {
    std::reverse(vertices.begin(), vertices.end());
    std::reverse(index.begin(), index.end());
  }

  // Collinear merge. Tolerance relative to the bounding-box diagonal (scale invariant).
  Vec2 lo = vertices[0], hi = vertices[0];
  for (const Vec2& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double merge_distance = kCollinearMergeTolerance * (hi - lo).norm();
  bool merged = false;
  for (bool changed = true; changed && vertices.size() >= 3;) {
    changed = false;
    std::vector<Vec2> out_v;
    std::vector<int> out_i;
    out_v.reserve(vertices.size());
    out_i.reserve(vertices.size());
    const std::size_t m = vertices.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Vec2& prev = out_v.empty() ? vertices[(i + m - 1) % m] : out_v.back();
      const Vec2& next = vertices[(i + 1) % m];
      if (PointSegmentDistance(vertices[i], prev, next) <= merge_distance) {
        changed = true;
        merged = true;
        continue;
      }
      out_v.push_back(vertices[i]);
      out_i.push_back(index[i]);
    }
    vertices = std::move(out_v);
    index = std::move(out_i);
  }
  if (vertices.size() < 3) {
    return Status::InvalidArgument(field + ": degenerate: all vertices lie within " +
                                   FormatDouble(merge_distance) + " of a line");
  }
  if (merged) {
    // Moving the boundary by merge_distance can only matter where it nearly touches itself.
    if (Status s = simplicity_error(FindSimplicityDefect(vertices), vertices,
                                    "self-intersecting after merging collinear vertices");
        !s.ok()) {
      return s;
    }
    if (!(SignedArea(vertices) > 0)) {
      return Status::InvalidArgument(field + ": polygon has zero area");
    }
  }
  if (kept != nullptr) *kept = index;
  return Polygon(std::move(vertices));
}

}  // namespace tolgrasp
