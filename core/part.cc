#include "core/part.h"

#include <cmath>
#include <utility>

#include "core/format.h"

namespace tolgrasp {

Result<Part> MakePart(std::string name, std::vector<Vec2> vertices, std::optional<Vec2> com,
                      const PolygonLimits& limits) {
  std::vector<int> kept;
  const bool closing = vertices.size() > 3 && ClosesOnItself(vertices);
  if (closing) vertices.pop_back();
  Result<Polygon> outline = Polygon::Make(std::move(vertices), "part.vertices", limits, &kept);
  if (!outline.ok()) return outline.status();
  Vec2 p_PC = outline->Centroid();
  if (com.has_value()) {
    p_PC = *com;
    if (!std::isfinite(p_PC.x()) || !std::isfinite(p_PC.y())) {
      return Status::InvalidArgument("part.center_of_mass: not finite: " + FormatPoint(p_PC));
    }
    if (std::abs(p_PC.x()) > limits.max_abs_coordinate ||
        std::abs(p_PC.y()) > limits.max_abs_coordinate) {
      return Status::InvalidArgument("part.center_of_mass: " + FormatPoint(p_PC) +
                                     " exceeds the coordinate limit of " +
                                     FormatDouble(limits.max_abs_coordinate) + " in magnitude");
    }
    // Inside the convex hull (closed), not necessarily inside the outline: the centre of mass
    // of a U-channel lies in its slot.
    if (!InsideConvexHull(outline->vertices(), p_PC)) {
      return Status::InvalidArgument("part.center_of_mass: " + FormatPoint(p_PC) +
                                     " lies outside the convex hull of part.vertices");
    }
  }
  return Part{std::move(name), std::move(outline).value(), p_PC, std::move(kept), closing};
}

}  // namespace tolgrasp
