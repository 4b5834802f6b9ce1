// A validated simple polygon in the part frame P.
//
// Invariants (established by Polygon::Make, the only way to build one, Box2D-style):
//   - at least 3 vertices, all finite and within PolygonLimits;
//   - counter-clockwise (positive signed area), so the interior lies to the LEFT of every
//     edge v_i -> v_{i+1} and LeftPerp(edge direction) is the inward normal;
//   - simple: no two non-adjacent edges touch, adjacent edges share only their vertex;
//   - no repeated vertices and no three consecutive collinear vertices (they are merged: a
//     vertex within kCollinearMergeTolerance * bounding-box diagonal of the segment joining its
//     neighbours is dropped, repeatedly, then simplicity is checked again).
// Make checks, in order: count and limits, finiteness and coordinate limits, repeated
// vertices anywhere (exact equality, sorted: O(n log n)), simplicity on the input order
// (exact predicates; edge names use input indices), area != 0, orientation, collinear merge.
// Edge i runs from vertex i to vertex (i + 1) mod n.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"
#include "core/vec2.h"

namespace tolgrasp {

struct PolygonLimits {
  std::size_t max_vertices = 4096;
  double max_abs_coordinate = 1e9;  // part units; keeps squared lengths far from overflow
};

class Polygon {
 public:
  // Validates and normalises `vertices` (either orientation). On failure the Status message
  // starts with `field` and names the offending index and value, e.g.
  //   "part.vertices[3]: repeats vertex 1 at (2, 0)".
  // If `kept` is given it receives, for every output vertex, the index of the input vertex it
  // came from (the input order is reversed when the input was clockwise).
  static Result<Polygon> Make(std::vector<Vec2> vertices, std::string_view field = "vertices",
                              const PolygonLimits& limits = {}, std::vector<int>* kept = nullptr);

  std::size_t size() const { return v_P_.size(); }
  const std::vector<Vec2>& vertices() const { return v_P_; }
  // Vertex i mod size(), so edges can be walked as vertex(i), vertex(i + 1).
  const Vec2& vertex(std::size_t i) const { return v_P_[i % v_P_.size()]; }

  double Area() const;        // > 0, squared part units
  Vec2 Centroid() const;      // area centroid, part frame
  double MaxRadius() const;   // r_max: largest centroid-to-vertex distance (Section V)
  double Diameter() const;    // largest vertex-to-vertex distance
  double Perimeter() const;

 private:
  explicit Polygon(std::vector<Vec2> v_P) : v_P_(std::move(v_P)) {}
  std::vector<Vec2> v_P_;
};

// Exact sign of the orientation of (a, b, c): +1 when c lies strictly to the left of the
// directed line a -> b (counter-clockwise turn), -1 to the right, 0 exactly collinear.
// Floating-point filter with an exact expansion-arithmetic fallback (Shewchuk's orient2d), so
// the combinatorial tests below never contradict one another.
int Orientation(const Vec2& a, const Vec2& b, const Vec2& c);

// Geometry on raw vertex lists (also used on perturbed parts, which are not Polygons).
double SignedArea(std::span<const Vec2> v);
Vec2 AreaCentroid(std::span<const Vec2> v);  // REQUIRES: SignedArea(v) != 0
// True when the closed polygon v_0..v_{n-1} has no self-intersection, no repeated vertex and
// no zero-length edge. O(n log n) or O(n^2) for small n; exact in the orientation predicate.
// Allocation-free for n <= kSimpleCheckSmallN (the hot path: it runs on every perturbation);
// larger inputs use an x-sorted sweep over a per-thread index array (allocation-free once it
// has grown to n).
bool IsSimplePolygon(std::span<const Vec2> v);
inline constexpr std::size_t kSimpleCheckSmallN = 64;

// The first defect that makes v non-simple, for error messages. Edges are named by their
// first vertex: edge i runs v_i -> v_{i+1 mod n}.
struct SimplicityDefect {
  enum class Kind { kNone, kTooFewVertices, kZeroLengthEdge, kOverlap, kCross };
  Kind kind = Kind::kNone;
  std::size_t edge_a = 0;  // kZeroLengthEdge, kOverlap (a then b = a + 1), kCross (a < b)
  std::size_t edge_b = 0;
};
SimplicityDefect FindSimplicityDefect(std::span<const Vec2> v);
// Convex hull, counter-clockwise, no collinear points.
std::vector<Vec2> ConvexHull(std::span<const Vec2> points);
// True when p is inside or on the boundary of the CCW convex polygon `hull` (a hull of 1 or 2
// points, from collinear input, contains exactly its points / its segment).
bool InsideConvex(std::span<const Vec2> hull, const Vec2& p);
// True when p is inside or on the boundary of the convex hull of `points`, without building
// the hull: O(n), allocation-free, exact (p is outside iff all points fit in an open
// half-plane whose boundary passes through p). Used on every perturbation.
bool InsideConvexHull(std::span<const Vec2> points, const Vec2& p);

// Relative size of the collinear-merge tolerance: a vertex whose distance from the segment
// joining its neighbours is at most this times the polygon's bounding-box diagonal is merged
// away. 1e-9 is seven orders above double rounding of typical inputs (decimal coordinates
// like 0.1 carry ~1e-17 relative error, a few operations ~1e-15) so intended collinear points
// always merge, and far below any real feature (0.1 nm on a 100 mm part).
inline constexpr double kCollinearMergeTolerance = 1e-9;

// Relative size of the closing-duplicate test: an outline whose last vertex lies within this
// times its bounding-box diagonal of its first "closes on itself" (GeoJSON, shapely, DXF and
// SVG repeat the first point at the end). The same 1e-9 as the collinear merge, for the same
// reason: far above the rounding of printed coordinates, far below any real edge.
inline constexpr double kClosingDuplicateTolerance = 1e-9;

// True when v has at least 2 vertices, all finite, and the last lies within
// kClosingDuplicateTolerance * bounding-box diagonal of the first (exactly equal included).
bool ClosesOnItself(std::span<const Vec2> v);

}  // namespace tolgrasp
