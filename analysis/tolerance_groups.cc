#include "analysis/tolerance_groups.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace tolgrasp::analysis {
namespace {

void SetCovariance(const Mat2& c, v1::Covariance2* out) {
  out->set_xx(c(0, 0));
  out->set_xy(c(0, 1));
  out->set_yy(c(1, 1));
}

double LargestSigma(const Mat2& c) {
  const Mat2 symmetric = 0.5 * (c + c.transpose());
  const Eigen::Vector2d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Mat2>(symmetric, Eigen::EigenvaluesOnly).eigenvalues();
  return std::sqrt(std::max(0.0, eigenvalues.maxCoeff()));
}

}  // namespace

const char* ToString(ToleranceGroup group) {
  switch (group) {
    case ToleranceGroup::kNearEdge:
      return "near_edge";
    case ToleranceGroup::kOther:
      return "other";
    case ToleranceGroup::kCom:
      return "com";
    case ToleranceGroup::kAll:
      return "all";
  }
  return "?";
}

std::optional<ToleranceGroup> ParseToleranceGroup(std::string_view name) {
  for (ToleranceGroup g : {ToleranceGroup::kNearEdge, ToleranceGroup::kOther,
                           ToleranceGroup::kCom, ToleranceGroup::kAll}) {
    if (name == ToString(g)) return g;
  }
  return std::nullopt;
}

std::vector<std::size_t> GroupVertices(ToleranceGroup group, std::size_t outline_size,
                                       std::size_t edge) {
  const std::size_t a = edge, b = (edge + 1) % outline_size;
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < outline_size; ++i) {
    const bool near = i == a || i == b;
    if ((group == ToleranceGroup::kNearEdge && near) || (group == ToleranceGroup::kOther && !near) ||
        group == ToleranceGroup::kAll) {
      out.push_back(i);
    }
  }
  return out;
}

v1::Tolerance ExplicitTolerance(const ResolvedJob& job) {
  const ToleranceModel& model = job.model.tolerance;
  const Part& part = job.model.part;
  v1::Tolerance out;
  out.set_preset(v1::Tolerance::PRESET_UNSPECIFIED);
  out.set_scale(1.0);
  out.set_com_at_centroid(model.com_at_centroid);
  if (!model.com_at_centroid && !model.com_covariance.isZero(0.0)) {
    SetCovariance(model.com_covariance, out.mutable_com_covariance());
  }
  for (std::size_t i = 0; i < part.outline.size(); ++i) {
    v1::VertexTolerance* o = out.add_vertex_overrides();
    o->set_vertex(static_cast<std::uint32_t>(part.input_index[i]));
    SetCovariance(model.vertex_covariance[i], o->mutable_covariance());
  }
  return out;
}

v1::Tolerance GroupTolerance(const ResolvedJob& job, ToleranceGroup group, std::size_t edge,
                             double sigma) {
  v1::Tolerance out = ExplicitTolerance(job);
  if (group == ToleranceGroup::kCom) {
    out.clear_com_covariance();
    out.set_com_sigma(sigma);
    return out;
  }
  for (std::size_t i : GroupVertices(group, job.model.part.outline.size(), edge)) {
    out.mutable_vertex_overrides(static_cast<int>(i))->set_sigma(sigma);
  }
  return out;
}

double OwnGroupSigma(const ResolvedJob& job, ToleranceGroup group, std::size_t edge) {
  const ToleranceModel& model = job.model.tolerance;
  if (group == ToleranceGroup::kCom) {
    return model.com_at_centroid ? 0.0 : LargestSigma(model.com_covariance);
  }
  double sigma = 0;
  for (std::size_t i : GroupVertices(group, job.model.part.outline.size(), edge)) {
    sigma = std::max(sigma, LargestSigma(model.vertex_covariance[i]));
  }
  return sigma;
}

std::vector<std::uint32_t> FileVertices(const ResolvedJob& job,
                                        const std::vector<std::size_t>& outline_vertices) {
  std::vector<std::uint32_t> out;
  for (std::size_t i : outline_vertices) {
    out.push_back(static_cast<std::uint32_t>(job.model.part.input_index[i]));
  }
  return out;
}

}  // namespace tolgrasp::analysis
