#include "import/containment.h"

#include <algorithm>

#include "core/polygon.h"

namespace tolgrasp {

Containment Locate(std::span<const Vec2> polygon, const Vec2& p) {
  const std::size_t n = polygon.size();
  bool inside = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    const int side = Orientation(a, b, p);
    if (side == 0 && std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
        std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y())) {
      return Containment::kBoundary;
    }
    // Edge crosses the ray from p towards +x: it straddles p's height (half-open) and p lies
    // on the side of the edge the ray leaves through.
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const bool upward = b.y() > a.y();
      if ((upward && side > 0) || (!upward && side < 0)) inside = !inside;
    }
  }
  return inside ? Containment::kInside : Containment::kOutside;
}

}  // namespace tolgrasp
