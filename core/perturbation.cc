#include "core/perturbation.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <Random123/philox.h>

#include "core/polygon.h"

namespace tolgrasp {
namespace {

// L with L L^T = c for a symmetric PSD 2x2 c (validated). Diagonal: exact square roots (the
// isotropic case stays axis-aligned); positive definite: Cholesky; singular and not diagonal
// (a degenerate, line-shaped tolerance): eigen-decomposition V sqrt(max(lambda, 0)).
Mat2 CovarianceFactor(const Mat2& c_in) {
  const Mat2 c = 0.5 * (c_in + c_in.transpose());
  Mat2 l = Mat2::Zero();
  if (c(0, 1) == 0) {
    l(0, 0) = std::sqrt(std::max(c(0, 0), 0.0));
    l(1, 1) = std::sqrt(std::max(c(1, 1), 0.0));
    return l;
  }
  if (c(0, 0) > 0 && c.determinant() > 0) {
    l(0, 0) = std::sqrt(c(0, 0));
    l(1, 0) = c(1, 0) / l(0, 0);
    l(1, 1) = std::sqrt(std::max(c(1, 1) - l(1, 0) * l(1, 0), 0.0));
    return l;
  }
  const Eigen::SelfAdjointEigenSolver<Mat2> eigen(c);
  const Eigen::Vector2d root = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return eigen.eigenvectors() * root.asDiagonal();
}

// A uniform double in the open interval (0, 1) from 64 random bits: the top 53 bits, offset by
// half a step so neither 0 (log(0) in Box-Muller) nor 1 can occur.
inline double OpenUniform(std::uint32_t hi, std::uint32_t lo) {
  const std::uint64_t bits = (static_cast<std::uint64_t>(hi) << 32) | lo;
  return (static_cast<double>(bits >> 11) + 0.5) * 0x1p-53;
}

// Two independent standard normals for draw `draw` of perturbation k: one Philox4x32-10 block
// keyed by the job seed with counter (k_lo, k_hi, draw, 0), then Box-Muller.
inline Vec2 StandardNormals(std::uint64_t seed, std::uint64_t k, std::uint32_t draw) {
  using Philox = r123::Philox4x32;
  const Philox::key_type key = {{static_cast<std::uint32_t>(seed),
                                 static_cast<std::uint32_t>(seed >> 32)}};
  const Philox::ctr_type counter = {{static_cast<std::uint32_t>(k),
                                     static_cast<std::uint32_t>(k >> 32), draw, 0}};
  const Philox::ctr_type bits = Philox()(counter, key);
  const double u1 = OpenUniform(bits.v[0], bits.v[1]);
  const double u2 = OpenUniform(bits.v[2], bits.v[3]);
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  return Vec2(radius * std::cos(angle), radius * std::sin(angle));
}

}  // namespace

const char* ToString(PerturbationStatus status) {
  switch (status) {
    case PerturbationStatus::kValid:
      return "valid";
    case PerturbationStatus::kNotSimple:
      return "not a simple counter-clockwise polygon";
    case PerturbationStatus::kComOutsideHull:
      return "centre of mass outside the convex hull";
  }
  return "unknown";
}

PerturbationSampler::PerturbationSampler(const Part& part, const ToleranceModel& tolerance,
                                         std::uint64_t seed)
    : nominal_v_P_(part.outline.vertices()),
      nominal_p_PC_(part.p_PC),
      com_chol_(CovarianceFactor(tolerance.com_covariance)),
      com_at_centroid_(tolerance.com_at_centroid),
      seed_(seed) {
  if (tolerance.vertex_covariance.size() != nominal_v_P_.size()) {
    throw std::invalid_argument(
        "PerturbationSampler: tolerance has " +
        std::to_string(tolerance.vertex_covariance.size()) + " vertex covariances for " +
        std::to_string(nominal_v_P_.size()) + " vertices");
  }
  vertex_chol_.reserve(nominal_v_P_.size());
  for (const Mat2& c : tolerance.vertex_covariance) vertex_chol_.push_back(CovarianceFactor(c));
}

PerturbationStatus PerturbationSampler::Sample(std::uint64_t k, PerturbedPart* out) const {
  const std::size_t n = nominal_v_P_.size();
  out->v_P.resize(n);  // no allocation once out has held a part of this size
  for (std::size_t i = 0; i < n; ++i) {
    const Mat2& l = vertex_chol_[i];
    if (l.isZero(0.0)) {
      out->v_P[i] = nominal_v_P_[i];  // exactly nominal, no draw needed
    } else {
      out->v_P[i] = nominal_v_P_[i] + l * StandardNormals(seed_, k, static_cast<std::uint32_t>(i));
    }
  }
  if (com_chol_.isZero(0.0)) {
    out->p_PC = nominal_p_PC_;
  } else {
    out->p_PC = nominal_p_PC_ + com_chol_ * StandardNormals(seed_, k, static_cast<std::uint32_t>(n));
  }
  if (!IsSimplePolygon(out->v_P) || !(SignedArea(out->v_P) > 0)) {
    return PerturbationStatus::kNotSimple;
  }
  if (com_at_centroid_) out->p_PC = AreaCentroid(out->v_P);
  if (!InsideConvexHull(out->v_P, out->p_PC)) return PerturbationStatus::kComOutsideHull;
  return PerturbationStatus::kValid;
}

}  // namespace tolgrasp
