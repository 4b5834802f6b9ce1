// Part perturbations: sample k of a job is a pure function of (seed, k), drawn from a
// counter-based generator (Random123 Philox4x32-10 keyed by the seed, counter = (k, draw)),
// so any split of [0, N) into shards or threads yields identical draws.
//
// Draws: key = (seed low 32 bits, seed high 32 bits); draw d of perturbation k is the block
// Philox4x32-10(counter = (k low, k high, d, 0)), whose four 32-bit words give two uniforms in
// (0, 1) (53 bits each) and, by Box-Muller, two independent standard normals z. Vertex i uses
// draw i, the centre of mass draw n (n = vertex count). x = nominal + L z with L L^T the
// covariance (Cholesky, or eigen-decomposition when singular); a zero covariance gives exactly
// the nominal value. com_at_centroid: C = the area centroid of the sampled polygon instead.
// Sample is allocation-free once `out` has held a part of the same size.
// Bit-identity across machines assumes the same std::log / std::sin / std::cos (one build, as
// in the container image); within one build it holds for any thread, shard or order.
#pragma once

#include <cstdint>
#include <vector>

#include "core/part.h"
#include "core/tolerance.h"
#include "core/vec2.h"

namespace tolgrasp {

// One sampled part. Same vertex count and order as the nominal outline. When Sample() says
// kValid, v_P is a simple CCW polygon and p_PC lies inside its convex hull; it may have
// near-collinear vertices and its convex/concave vertices may differ from the nominal's.
struct PerturbedPart {
  std::vector<Vec2> v_P;
  Vec2 p_PC = Vec2::Zero();
};

enum class PerturbationStatus {
  kValid,
  kNotSimple,         // self-intersecting or orientation flipped: not a manufacturable part
  kComOutsideHull,    // centre of mass outside the perturbed convex hull: unphysical
};
const char* ToString(PerturbationStatus status);

// Thread-safe (const after construction): many threads may sample from one sampler.
class PerturbationSampler {
 public:
  // REQUIRES: ValidateTolerance(tolerance, part.outline.size()).ok() (a size mismatch throws
  // std::invalid_argument; EvaluateShard validates first and returns the Status instead).
  PerturbationSampler(const Part& part, const ToleranceModel& tolerance, std::uint64_t seed);

  // Writes perturbation k into *out (reusing its storage) and classifies it. Policy
  // (docs/model.md): invalid samples are not resampled; they count as failures for every
  // grasp and are reported as rejected.
  PerturbationStatus Sample(std::uint64_t k, PerturbedPart* out) const;

 private:
  std::vector<Vec2> nominal_v_P_;
  Vec2 nominal_p_PC_;
  std::vector<Mat2> vertex_chol_;  // lower Cholesky-like factors L with L L^T = covariance
  Mat2 com_chol_;
  bool com_at_centroid_;
  std::uint64_t seed_;
};

}  // namespace tolgrasp
