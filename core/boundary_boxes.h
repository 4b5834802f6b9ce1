// Axis-aligned bounding boxes over runs of a polygon's boundary, two levels deep: the
// per-perturbation structure that lets f_C (core/first_contact.h) and the push's searches
// (core/push.h: pivot sweep, slip obstruction) skip every part of the outline that provably
// cannot matter to them, for ANY approach direction.
//
// Why per perturbation and not per approach direction: at configuration 3 a perturbation has
// thousands of grasps but only 3-14 per approach direction (|Phi| = 15 directions per S_C
// edge, and the reachability filter drops many), so any O(n) build per direction costs about
// as much as the O(n) walks it saves (measured: a bucketed per-direction lower envelope made
// whole f_gamma 20-30% slower, docs/results.md). This structure is built once per perturbation
// in O(n) and queried by every grasp.
//
// Layout: chunk c holds edges [c * kChunk, min((c + 1) * kChunk, n)) (edge i runs v_i ->
// v_{i+1 mod n}) and its box covers all their endpoints, so every point of those edges lies
// in it; group g holds chunks [g * kGroup, ...) with the union box. Boundary runs are spatially
// compact on traced outlines, so most boxes are small.
//
// Exactness: callers skip a chunk only when a bound computed from its box (in real arithmetic
// within 1e-9 of the coordinates' scale, far above the ~1e-16 relative rounding of the
// walks' own dot products) shows that no feature in it can pass the walk's own tests; the
// features they do visit go through exactly the walk's arithmetic, in the walk's order where
// order matters. So results are bit-identical to the walks (tests/core/boundary_boxes_test.cc).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "core/vec2.h"

namespace tolgrasp {

class BoundaryBoxes {
 public:
  // Below this many vertices the walks are as fast; callers then pass no structure.
  static constexpr std::size_t kMinVertices = 24;
  static constexpr std::size_t kChunk = 8;  // edges per chunk
  static constexpr std::size_t kGroup = 8;  // chunks per group

  struct Box {
    double cx = 0, cy = 0;  // centre, part frame
    double hx = 0, hy = 0;  // half extents (>= 0)
    // Projection onto direction u: [centre(u) - extent(u), centre(u) + extent(u)].
    double centre(const Vec2& u) const { return cx * u.x() + cy * u.y(); }
    double extent(const Vec2& u) const { return hx * std::abs(u.x()) + hy * std::abs(u.y()); }
    // A scale for margins: coordinates of the box's points are at most this large.
    double scale() const { return std::abs(cx) + std::abs(cy) + hx + hy; }
  };

  // REQUIRES: v_P.size() >= 3; v_P outlives the queries.
  void Build(std::span<const Vec2> v_P);

  std::span<const Vec2> vertices() const { return v_P_; }
  std::size_t chunks() const { return chunk_box_.size(); }
  std::size_t groups() const { return group_box_.size(); }
  std::size_t first_edge(std::size_t chunk) const { return chunk * kChunk; }
  std::size_t end_edge(std::size_t chunk) const {
    return std::min((chunk + 1) * kChunk, v_P_.size());
  }
  std::size_t chunk_of_edge(std::size_t edge) const { return edge / kChunk; }
  const Box& chunk_box(std::size_t chunk) const { return chunk_box_[chunk]; }
  const Box& group_box(std::size_t group) const { return group_box_[group]; }
  // The largest Box::scale() of all boxes: one margin per query instead of one per box.
  double scale() const { return scale_; }

  // Calls visit(chunk) for every chunk, in increasing order (the walks' order), except those
  // for which skip(box) is true for their group's box or their own box.
  template <class Skip, class Visit>
  void ForEachChunk(const Skip& skip, const Visit& visit) const {
    for (std::size_t g = 0; g < group_box_.size(); ++g) {
      if (skip(group_box_[g])) continue;
      const std::size_t last = std::min((g + 1) * kGroup, chunk_box_.size());
      for (std::size_t c = g * kGroup; c < last; ++c) {
        if (!skip(chunk_box_[c])) visit(c);
      }
    }
  }

 private:
  std::span<const Vec2> v_P_;
  std::vector<Box> chunk_box_, group_box_;
  double scale_ = 0;
};

}  // namespace tolgrasp
