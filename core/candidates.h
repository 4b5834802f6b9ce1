// Candidate grasp generation (Section IV-D, MECHANICS.md section 2): the RDP-filtered shape
// S_C, contact points by sample density rho, and the approach-angle set Phi.
#pragma once

#include <cstddef>
#include <vector>

#include "core/grasp.h"
#include "core/part.h"
#include "core/status.h"

namespace tolgrasp {

struct CandidateParams {
  double filter_fraction = 0.0;  // d_C as a fraction of r_max; 0 = collinear merge only
  double density = 1.5;          // rho: contact points per mean S_C edge length
  std::vector<double> angles;    // Phi, radians, each in (-pi/2, pi/2)
  bool both_sides_at_zero = false;  // at phi = 0 emit the jaw on both sides
};

struct CandidateLimits {
  std::size_t max_candidates = 200000;
};

// `count` angles evenly spaced over [-range, range] radians (count odd, so 0 is included;
// count 1 gives {0}).
std::vector<double> EvenAngles(int count, double range);

// The filtered shape S_C as vertex indices into S_0 (a CCW subsequence of its vertices), per
// the polygon RDP extension: open at each edge, RDP with distance d (part units), close, keep
// the result with the fewest vertices (ties: smaller max deviation, then lower edge index).
std::vector<int> FilterPolygonRdp(const Polygon& outline, double d);

// All candidate grasps, in a deterministic order (by S_C edge, contact point, then angle).
// Errors name "candidates.density", "candidates.angles[i]", "candidates.filter" and the value,
// or RESOURCE_EXHAUSTED naming "candidates" and the limit.
Result<std::vector<Grasp>> GenerateCandidates(const Part& part, const CandidateParams& params,
                                              const CandidateLimits& limits = {});

}  // namespace tolgrasp
