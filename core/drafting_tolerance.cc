#include "core/drafting_tolerance.h"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tolgrasp {
namespace {

// ISO 2768-1:1989, Table 1 "Permissible deviations for linear dimensions except for broken
// edges", in mm. A range is "over the previous upper bound, up to and including its own";
// the first is "from 0.5 up to and including 3". Not-specified cells are NaN.
constexpr double kNotSpecified = std::numeric_limits<double>::quiet_NaN();
constexpr std::array<double, 8> kRangeUpper = {3, 6, 30, 120, 400, 1000, 2000, 4000};
constexpr double kRangeLower = 0.5;
constexpr std::array<std::array<double, 8>, 4> kDeviation = {{
    {0.05, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, kNotSpecified},  // f (fine)
    {0.1, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2, 2.0},              // m (medium)
    {0.2, 0.3, 0.5, 0.8, 1.2, 2.0, 3.0, 4.0},              // c (coarse)
    {kNotSpecified, 0.5, 1.0, 1.5, 2.5, 4.0, 6.0, 8.0},    // v (very coarse)
}};

std::optional<std::size_t> RangeIndex(double size_mm) {
  if (!std::isfinite(size_mm) || size_mm < kRangeLower) return std::nullopt;
  for (std::size_t r = 0; r < kRangeUpper.size(); ++r) {
    if (size_mm <= kRangeUpper[r]) return r;
  }
  return std::nullopt;
}

Vec2 OutwardNormal(const Vec2& from, const Vec2& to) {
  const Vec2 d = (to - from).normalized();
  return Vec2(d.y(), -d.x());  // right of the edge: outward for a counter-clockwise polygon
}

}  // namespace

std::optional<double> Iso2768Deviation(Iso2768Class c, double size_mm) {
  const std::optional<std::size_t> r = RangeIndex(size_mm);
  if (!r) return std::nullopt;
  const double d = kDeviation[static_cast<std::size_t>(c)][*r];
  if (std::isnan(d)) return std::nullopt;
  return d;
}

std::optional<double> Iso2768RangeUpper(double size_mm) {
  const std::optional<std::size_t> r = RangeIndex(size_mm);
  if (!r) return std::nullopt;
  return kRangeUpper[*r];
}

Vec2 VertexNormal(const Polygon& outline, std::size_t i) {
  const std::size_t n = outline.size();
  const Vec2& prev = outline.vertex(i + n - 1);
  const Vec2& here = outline.vertex(i);
  const Vec2& next = outline.vertex(i + 1);
  // The two normals are never opposite: a Polygon has no edge folding back on the previous.
  return (OutwardNormal(prev, here) + OutwardNormal(here, next)).normalized();
}

std::vector<Mat2> ProfileCovariances(const Polygon& outline, double zone_width,
                                     double tangent_sigma) {
  if (!std::isfinite(zone_width) || zone_width < 0 || !std::isfinite(tangent_sigma) ||
      tangent_sigma < 0) {
    throw std::invalid_argument("ProfileCovariances: zone width and tangent sigma must be "
                                "finite and >= 0");
  }
  const double sigma = zone_width / (2.0 * kSigmasPerLimit);
  std::vector<Mat2> covariances;
  covariances.reserve(outline.size());
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Vec2 normal = VertexNormal(outline, i);
    const Vec2 tangent(-normal.y(), normal.x());
    covariances.push_back(sigma * sigma * normal * normal.transpose() +
                          tangent_sigma * tangent_sigma * tangent * tangent.transpose());
  }
  return covariances;
}

}  // namespace tolgrasp
