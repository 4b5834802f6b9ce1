#include "core/tolerance.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "core/format.h"

namespace tolgrasp {
namespace {

std::string FormatMatrix(const Mat2& m) {
  return "[[" + FormatDouble(m(0, 0)) + ", " + FormatDouble(m(0, 1)) + "], [" +
         FormatDouble(m(1, 0)) + ", " + FormatDouble(m(1, 1)) + "]]";
}

Status ValidateCovariance(const Mat2& c, const std::string& field) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(c.data()[i])) {
      return Status::InvalidArgument(field + ": not finite: " + FormatMatrix(c));
    }
  }
  const double scale = c.cwiseAbs().maxCoeff();
  if (std::abs(c(0, 1) - c(1, 0)) > kCovarianceTolerance * scale) {
    return Status::InvalidArgument(field + ": not symmetric: " + FormatMatrix(c));
  }
  // Eigenvalues of the symmetric part; a tiny negative one is rounding of a singular matrix.
  const Mat2 symmetric = 0.5 * (c + c.transpose());
  const Eigen::Vector2d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Mat2>(symmetric, Eigen::EigenvaluesOnly).eigenvalues();
  if (eigenvalues.minCoeff() < -kCovarianceTolerance * scale) {
    return Status::InvalidArgument(field + ": not positive semi-definite: " + FormatMatrix(c) +
                                   " has eigenvalue " + FormatDouble(eigenvalues.minCoeff()));
  }
  return Status::Ok();
}

}  // namespace

ToleranceModel ToleranceModel::Isotropic(std::size_t n, double vertex_sigma, double com_sigma) {
  ToleranceModel model;
  model.vertex_covariance.assign(n, vertex_sigma * vertex_sigma * Mat2::Identity());
  model.com_covariance = com_sigma * com_sigma * Mat2::Identity();
  return model;
}

ToleranceModel ToleranceModel::PaperPreset(std::size_t n, double r_max) {
  ToleranceModel model;
  model.vertex_covariance.assign(n, kPaperVertexVarianceFactor * r_max * Mat2::Identity());
  model.com_covariance = kPaperComVarianceFactor * r_max * Mat2::Identity();
  return model;
}

bool ToleranceModel::IsZero() const {
  return com_covariance.isZero(0.0) &&
         std::all_of(vertex_covariance.begin(), vertex_covariance.end(),
                     [](const Mat2& c) { return c.isZero(0.0); });
}

Status ValidateTolerance(const ToleranceModel& tolerance, std::size_t num_vertices) {
  if (tolerance.vertex_covariance.size() != num_vertices) {
    return Status::InvalidArgument(
        "tolerance.vertex_covariance: has " + std::to_string(tolerance.vertex_covariance.size()) +
        " entries, the outline has " + std::to_string(num_vertices) + " vertices");
  }
  for (std::size_t i = 0; i < num_vertices; ++i) {
    Status s = ValidateCovariance(tolerance.vertex_covariance[i],
                                  "tolerance.vertex_covariance[" + std::to_string(i) + "]");
    if (!s.ok()) return s;
  }
  return ValidateCovariance(tolerance.com_covariance, "tolerance.com_covariance");
}

}  // namespace tolgrasp
