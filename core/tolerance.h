// The tolerance model of Section III-A: independent 2-D Gaussians on every vertex of S_0 and
// on the centre of mass, centred on their nominal values.
#pragma once

#include <cstddef>
#include <vector>

#include "core/status.h"
#include "core/vec2.h"

namespace tolgrasp {

// The paper's defaults (Section V): variance = factor * r_max, in squared part units. Read
// literally: the parts were traced in pixels with r_max ~ 100, giving sigma of a few percent
// of r_max (sqrt(0.2 * 100) = 4.5 px); in other units this preset is scale-dependent, so plain
// sigmas (Isotropic) are the unit-safe choice.
inline constexpr double kPaperVertexVarianceFactor = 0.2;
inline constexpr double kPaperComVarianceFactor = 0.7;

// Relative tolerance of the symmetry and PSD checks: |c01 - c10| and the most negative
// eigenvalue may be this times the largest entry. 1e-12 absorbs the rounding of a covariance
// computed as R diag R^T from a rotation (a few ulps) and rejects any real indefiniteness.
inline constexpr double kCovarianceTolerance = 1e-12;

struct ToleranceModel {
  std::vector<Mat2> vertex_covariance;  // one per outline vertex, squared part units, PSD
  Mat2 com_covariance = Mat2::Zero();   // squared part units, PSD
  bool com_at_centroid = false;         // C of each perturbation = its own area centroid (V-E)

  // Isotropic model: sigma (standard deviation, part units) for all n vertices and for C.
  static ToleranceModel Isotropic(std::size_t n, double vertex_sigma, double com_sigma);
  // The paper's preset: vertex variance 0.2 * r_max, C variance 0.7 * r_max, read literally as
  // variances in squared part units (docs/model.md explains why).
  static ToleranceModel PaperPreset(std::size_t n, double r_max);

  bool IsZero() const;
};

// Checks sizes, finiteness, symmetry and positive semi-definiteness (to kCovarianceTolerance);
// errors name
// "tolerance.vertex_covariance[i]" / "tolerance.com_covariance" and the value.
Status ValidateTolerance(const ToleranceModel& tolerance, std::size_t num_vertices);

}  // namespace tolgrasp
