// The part as seen by a jaw approaching along one direction a_P: a bucketed range-minimum
// structure over the polygon's lateral coordinate that answers f_C (core/first_contact.h) for
// any grasp with that approach direction without scanning all n vertices.
//
// Frame and keys. With d0 = LeftPerp(a_P) (the side +1 jaw direction), every vertex i gets
//   key_i   = v_i.x * d0.x + v_i.y * d0.y   (lateral coordinate, absolute; side -1 uses -key_i)
//   along_i = v_i.x * a.x  + v_i.y * a.y    (travel coordinate, absolute)
// computed with exactly the operations FindFirstContact uses, so that its relative values
// lat = +-key_i - lat_p and along = along_i - along_p are the same doubles (negation is
// exact, and rounding of x - c is monotone in x).
//
// Structure (O(n) to build, no comparison sort): the key range is cut into B ~ n / 4 equal
// buckets. Each bucket holds its vertices (with their key range and the smallest along) and
// the edges whose key interval meets it; an edge spanning more than kMaxEdgeSpan buckets goes
// to a short list scanned by every query. Buckets are grouped by kBucketsPerGroup into groups
// with the same summary, so a query touches O(n / (4 kBucketsPerGroup) + kBucketsPerGroup)
// summaries plus the members of the <= 4 buckets at the strip's two ends.
//
// Query (FirstContactOf) for a grasp with the same a_P and the jaw strip 0 <= lat <= w:
//   - vertices: buckets (and groups) lying wholly inside the strip offer their smallest
//     along (exact, since x - along_p is monotone); only the bucket(s) attaining the minimum
//     are scanned, to break exact ties by vertex index as the walk does; buckets cut by the
//     strip's ends are scanned vertex by vertex with the reference's own strip test;
//   - corner crossings: an edge whose endpoints lie strictly on either side of a corner's
//     line has its key interval around that line's key, so only the edges registered in the
//     line's bucket (and the long list) are tested, with the reference's own arithmetic.
// The winner is the smallest (along, walk position) with walk order v_0, e_0 corner 0,
// e_0 corner w, v_1, ... -- the reference's strict-< walk keeps the first minimum in that
// order. The reference also skips an edge whose endpoints both lie at or above the best so
// far; that skip can change its answer only when rounding puts a crossing below both of its
// endpoints, which the query detects and then falls back to FindFirstContact. Result:
// bit-identical to FindFirstContact (tests/core/jaw_envelope_test.cc).
//
// Not thread-safe (the fallback counter is mutable): one per thread. Storage is reused by
// Build, so steady state allocates nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/first_contact.h"
#include "core/grasp.h"
#include "core/vec2.h"

namespace tolgrasp {

class JawEnvelope {
 public:
  // Below this many vertices the plain walk is as fast as the structure; Build still works.
  static constexpr std::size_t kMinVertices = 24;
  static constexpr std::size_t kVerticesPerBucket = 4;
  static constexpr std::size_t kBucketsPerGroup = 8;
  static constexpr std::size_t kMaxEdgeSpan = 4;

  // REQUIRES: v_P has >= 3 vertices and outlives the queries; a_P unit.
  void Build(std::span<const Vec2> v_P, const Vec2& a_P);

  // The approach direction the structure was built for (compared bitwise by callers).
  const Vec2& a_P() const { return a_P_; }
  bool built() const { return !v_P_.empty(); }

  // == FindFirstContact(v_P, grasp, width) bit for bit. REQUIRES: built(); grasp.a_P ==
  // a_P() exactly (else, or for side other than +-1, it falls back to FindFirstContact).
  FirstContact FirstContactOf(const Grasp& grasp, double width) const;

  // Queries answered by the plain walk because of a rounding hazard (see above), since Build.
  std::uint64_t fallbacks() const { return fallbacks_; }

  // For searches other than f_C (the push's pivot sweep, push.cc): a superset of the vertices
  // with key in [key_lo, key_hi] and along <= along_max, and of the edges whose key interval
  // meets [key_lo, key_hi] and whose lower endpoint has along <= along_max, as bitmaps of n
  // bits (bit i of word i / 64) valid until the next call. Buckets and groups whose smallest
  // along exceeds along_max are skipped whole. Callers apply their own exact tests to what is
  // marked, so a feature may be marked that fails them, never the reverse.
  struct Marked {
    std::span<const std::uint64_t> vertices, edges;
  };
  Marked MarkNear(double key_lo, double key_hi, double along_max) const;

 private:
  std::size_t BucketOf(double key) const;

  std::span<const Vec2> v_P_;
  Vec2 a_P_ = Vec2::Zero();
  std::vector<double> key_, along_;
  double key_min_ = 0, inv_bucket_width_ = 0;
  std::size_t buckets_ = 0, groups_ = 0;
  // Bucket b's vertices: bucket_vertex_[vertex_start_[b] .. vertex_start_[b + 1]).
  std::vector<std::uint32_t> vertex_start_, bucket_vertex_;
  // Summaries of buckets, then of groups (index buckets_ + g): key range and smallest along
  // of their vertices (+inf / -inf when empty).
  std::vector<double> sum_key_lo_, sum_key_hi_, sum_along_min_;
  // Bucket b's edges: bucket_edge_[edge_start_[b] .. edge_start_[b + 1]).
  std::vector<std::uint32_t> edge_start_, bucket_edge_;
  std::vector<std::uint32_t> long_edges_;
  // Per bucket, then group: smallest along over the lower endpoints of its registered edges.
  std::vector<double> sum_edge_along_min_;
  mutable std::vector<std::uint64_t> marked_vertices_, marked_edges_;
  std::vector<std::uint32_t> scratch_, cursor_;  // build only
  mutable std::uint64_t fallbacks_ = 0;
};

}  // namespace tolgrasp
