#include "import/arc.h"

#include <algorithm>
#include <cmath>

#include "core/format.h"

namespace tolgrasp {
namespace {

constexpr double kHalfTurnDeg = 180.0;
constexpr double kPi = kFullTurn / 2.0;

// The angle `t` is passed when going from `start` by `sweep`.
bool Passes(const Arc& arc, double t) {
  const double offset = arc.sweep > 0 ? t - arc.start : arc.start - t;
  const double wrapped = offset - kFullTurn * std::floor(offset / kFullTurn);
  return wrapped <= std::abs(arc.sweep);
}

}  // namespace

Vec2 Arc::PointAt(double angle) const {
  return center + radius * Vec2(std::cos(angle), std::sin(angle));
}

bool Arc::IsFullCircle() const { return std::abs(sweep) >= kFullTurn; }

Arc ArcFromBulge(const Vec2& a, const Vec2& b, double bulge) {
  const Vec2 chord = b - a;
  Arc arc;
  arc.center = 0.5 * (a + b) + LeftPerp(chord) * ((1.0 - bulge * bulge) / (4.0 * bulge));
  arc.radius = chord.norm() * (1.0 + bulge * bulge) / (4.0 * std::abs(bulge));
  arc.start = std::atan2(a.y() - arc.center.y(), a.x() - arc.center.x());
  arc.sweep = 4.0 * std::atan(bulge);
  return arc;
}

Arc ArcFromDegrees(const Vec2& center, double radius, double start_deg, double end_deg) {
  double sweep_deg = end_deg - start_deg;
  sweep_deg -= 2 * kHalfTurnDeg * std::floor(sweep_deg / (2 * kHalfTurnDeg));  // [0, 360)
  if (sweep_deg == 0) sweep_deg = 2 * kHalfTurnDeg;
  Arc arc;
  arc.center = center;
  arc.radius = radius;
  arc.start = start_deg * kPi / kHalfTurnDeg;
  arc.sweep = sweep_deg == 2 * kHalfTurnDeg ? kFullTurn : sweep_deg * kPi / kHalfTurnDeg;
  return arc;
}

void ArcBounds(const Arc& arc, Vec2* lo, Vec2* hi) {
  *lo = arc.Start().cwiseMin(arc.End());
  *hi = arc.Start().cwiseMax(arc.End());
  for (int k = 0; k < 4; ++k) {
    const double t = k * kPi / 2;
    if (arc.IsFullCircle() || Passes(arc, t)) {
      *lo = lo->cwiseMin(arc.PointAt(t));
      *hi = hi->cwiseMax(arc.PointAt(t));
    }
  }
}

Result<std::size_t> ArcChordCount(const Arc& arc, double chord_tolerance) {
  // Sagitta of a chord spanning angle phi: r (1 - cos(phi / 2)) = 2 r sin^2(phi / 4) <= T
  // <=> phi <= 4 asin(sqrt(T / (2 r))), the form without cancellation for T << r.
  const double max_angle =
      chord_tolerance >= arc.radius
          ? kMaxChordAngle
          : std::min(kMaxChordAngle,
                     4.0 * std::asin(std::sqrt(chord_tolerance / (2.0 * arc.radius))));
  const double chords = std::ceil(std::abs(arc.sweep) / max_angle);
  if (!(chords <= static_cast<double>(kMaxChordsPerArc))) {
    return Status::InvalidArgument(
        "chord tolerance: " + FormatDouble(chord_tolerance) + " on an arc of radius " +
        FormatDouble(arc.radius) + " needs more than " + std::to_string(kMaxChordsPerArc) +
        " chords, got " + FormatDouble(chords));
  }
  return std::max<std::size_t>(1, static_cast<std::size_t>(chords));
}

std::vector<Vec2> ArcInteriorPoints(const Arc& arc, std::size_t chords) {
  std::vector<Vec2> points;
  if (chords < 2) return points;
  points.reserve(chords - 1);
  for (std::size_t k = 1; k < chords; ++k) {
    points.push_back(arc.PointAt(arc.start + arc.sweep * static_cast<double>(k) /
                                                 static_cast<double>(chords)));
  }
  return points;
}

}  // namespace tolgrasp
