// Tolerances as drafters write them, turned into the per-vertex covariances of the tolerance
// model (core/tolerance.h): an ISO 2768-1 general tolerance class and a profile tolerance zone.
// Both read the drawing's limit as a 3-sigma bound of a Gaussian (99.73% of parts inside).
// Pure functions; docs/formats.md states the table and the choices.
#pragma once

#include <optional>
#include <vector>

#include "core/polygon.h"
#include "core/vec2.h"

namespace tolgrasp {

// ISO 2768-1:1989 tolerance classes for linear dimensions.
enum class Iso2768Class { kFine, kMedium, kCoarse, kVeryCoarse };

// ISO 2768-1 Table 1: the permissible deviation +-d (mm) of a linear dimension of nominal size
// `size_mm` (mm) in class `c`. Ranges: 0.5..3, (3, 6], (6, 30], (30, 120], (120, 400],
// (400, 1000], (1000, 2000], (2000, 4000]. nullopt where the table gives no value: below
// 0.5 mm or above 4000 mm, class f above 2000 mm, class v up to 3 mm.
std::optional<double> Iso2768Deviation(Iso2768Class c, double size_mm);

// The upper bound (mm) of the Table 1 size range that `size_mm` falls in (for messages and
// docs); nullopt outside 0.5..4000.
std::optional<double> Iso2768RangeUpper(double size_mm);

// The drawing's limit +-d read as 3 sigma.
inline constexpr double kSigmasPerLimit = 3.0;

// Profile tolerance zone of width `zone_width` (part units) around the nominal outline: vertex
// i moves along its normal n_i, the unit bisector of the outward normals of edges i-1 and i,
// with sigma = zone_width / 6 (the zone's half width +-zone/2 as 3 sigma), and with
// `tangent_sigma` along the perpendicular of n_i. Covariance of vertex i, in the part frame:
//   sigma^2 n_i n_i^T + tangent_sigma^2 t_i t_i^T   (squared part units, PSD, rank 1 when
//   tangent_sigma = 0).
// REQUIRES: zone_width, tangent_sigma finite and >= 0. `outline` is counter-clockwise with no
// collinear or folding-back vertices (a Polygon), so the bisector is always defined.
std::vector<Mat2> ProfileCovariances(const Polygon& outline, double zone_width,
                                     double tangent_sigma = 0.0);

// n_i of ProfileCovariances: the unit bisector of the outward normals of the edges meeting
// at vertex i (outward for convex and reflex vertices alike).
Vec2 VertexNormal(const Polygon& outline, std::size_t i);

}  // namespace tolgrasp
