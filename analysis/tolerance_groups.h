// Tolerance groups of the bound study (Section V-E): which part of a part's tolerance a sigma
// applies to, and the job tolerance that sets one group to an isotropic sigma while every
// other vertex and the centre of mass keep the part's own tolerance.
//
// Groups, for one grasp g whose jaw 1 is pushed against S_0 edge e = g.edge:
//   near_edge  the two ends of edge e (outline vertices e and e + 1): they and C decide the push
//   other      every other outline vertex: they decide closure
//   com        the centre of mass (not applicable when C is each perturbation's centroid)
//   all        every vertex together (C held)
// Every job tolerance is written out explicitly (no preset, scale 1, one covariance override
// per outline vertex), so the sampler sees exactly the part's own covariances outside the
// group and sigma^2 I inside it. The standard-normal draws of perturbation k do not depend on
// the covariances (core/perturbation.h), so Q(sigma) uses common random numbers: the same
// draws scaled by sigma at every sigma.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "proto/convert.h"

namespace tolgrasp::analysis {

namespace v1 = ::tolgrasp::v1;

enum class ToleranceGroup { kNearEdge, kOther, kCom, kAll };
const char* ToString(ToleranceGroup group);
// "near_edge", "other", "com", "all"; nullopt for anything else.
std::optional<ToleranceGroup> ParseToleranceGroup(std::string_view name);

// Outline vertex indices (ascending) of `group` for a grasp on S_0 edge `edge`; empty for com.
// REQUIRES: edge < outline_size.
std::vector<std::size_t> GroupVertices(ToleranceGroup group, std::size_t outline_size,
                                       std::size_t edge);

// The resolved tolerance of `job` written as an explicit Tolerance that ResolveJob turns back
// into the same ToleranceModel, bit for bit.
v1::Tolerance ExplicitTolerance(const ResolvedJob& job);

// ExplicitTolerance with the group's vertices (or C) set to sigma^2 I. REQUIRES: sigma >= 0,
// finite; for com, !job.model.tolerance.com_at_centroid.
v1::Tolerance GroupTolerance(const ResolvedJob& job, ToleranceGroup group, std::size_t edge,
                             double sigma);

// The part's own standard deviation for the group: the largest sqrt(eigenvalue) of the
// group's covariances (0 for a zero tolerance).
double OwnGroupSigma(const ResolvedJob& job, ToleranceGroup group, std::size_t edge);

// Part-file vertex indices of outline vertices (as the result files report them), in the
// order given.
std::vector<std::uint32_t> FileVertices(const ResolvedJob& job,
                                        const std::vector<std::size_t>& outline_vertices);

}  // namespace tolgrasp::analysis
