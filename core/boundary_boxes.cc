#include "core/boundary_boxes.h"

#include <limits>

namespace tolgrasp {
namespace {

struct Bounds {
  double x_lo = std::numeric_limits<double>::infinity(), y_lo = x_lo;
  double x_hi = -std::numeric_limits<double>::infinity(), y_hi = x_hi;
  void Add(const Vec2& p) {
    x_lo = std::min(x_lo, p.x());
    x_hi = std::max(x_hi, p.x());
    y_lo = std::min(y_lo, p.y());
    y_hi = std::max(y_hi, p.y());
  }
  void Add(const Bounds& b) {
    x_lo = std::min(x_lo, b.x_lo);
    x_hi = std::max(x_hi, b.x_hi);
    y_lo = std::min(y_lo, b.y_lo);
    y_hi = std::max(y_hi, b.y_hi);
  }
  // Centre and half extents, widened by a relative 1e-12 so the box still contains every
  // endpoint after the rounding of (lo + hi) / 2 and (hi - lo) / 2.
  BoundaryBoxes::Box ToBox() const {
    BoundaryBoxes::Box box;
    box.cx = 0.5 * (x_lo + x_hi);
    box.cy = 0.5 * (y_lo + y_hi);
    const double pad = 1e-12 * (std::abs(x_lo) + std::abs(x_hi) + std::abs(y_lo) + std::abs(y_hi));
    box.hx = 0.5 * (x_hi - x_lo) + pad;
    box.hy = 0.5 * (y_hi - y_lo) + pad;
    return box;
  }
};

}  // namespace

void BoundaryBoxes::Build(std::span<const Vec2> v_P) {
  v_P_ = v_P;
  const std::size_t n = v_P.size();
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  const std::size_t groups = (chunks + kGroup - 1) / kGroup;
  chunk_box_.resize(chunks);
  group_box_.resize(groups);
  Bounds group;
  scale_ = 0;
  for (std::size_t c = 0; c < chunks; ++c) {
    Bounds chunk;
    const std::size_t last = std::min((c + 1) * kChunk, n);
    for (std::size_t i = c * kChunk; i < last; ++i) chunk.Add(v_P[i]);
    chunk.Add(v_P[last == n ? 0 : last]);  // the run's last edge ends there
    chunk_box_[c] = chunk.ToBox();
    scale_ = std::max(scale_, chunk_box_[c].scale());
    group.Add(chunk);
    if ((c + 1) % kGroup == 0 || c + 1 == chunks) {
      group_box_[c / kGroup] = group.ToBox();
      group = Bounds();
    }
  }
}

}  // namespace tolgrasp
