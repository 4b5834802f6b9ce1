// The tolerance model of Section III-A: independent 2-D Gaussians on every vertex of S_0 and
// on the centre of mass, centred on their nominal values.
#pragma once

#include <cstddef>
#include <vector>

#include "core/status.h"
#include "core/vec2.h"

namespace tolgrasp {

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

// Checks sizes, finiteness and positive semi-definiteness; errors name
// "tolerance.vertex_covariance[i]" / "tolerance.com_covariance" and the value.
Status ValidateTolerance(const ToleranceModel& tolerance, std::size_t num_vertices);

}  // namespace tolgrasp
