// Candidate grasp generation (Section IV-D, MECHANICS.md section 2): the RDP-filtered shape
// S_C, contact points by sample density rho, and the approach-angle set Phi.
#pragma once

#include <cstddef>
#include <vector>

#include "core/grasp.h"
#include "core/part.h"
#include "core/status.h"

namespace tolgrasp {

// A jaw face within this angle (its sine, dimensionless) of the contacted S_0 edge counts as
// flush: then either side keeps the jaw outside the part and the paper's fixed side (+1, left)
// is used, or both with both_sides_at_zero. Unit vectors carry ~1e-16 rounding, so 1e-9 only
// catches the exactly-flush case (phi = 0 on an unfiltered edge) and never a real tilt.
inline constexpr double kFlushTolerance = 1e-9;

// Relative slack when rounding density * len / mean_len to a point count: lengths computed
// from rotated coordinates differ by a few ulps (1e-16 relative), so without slack an exact
// half (4.5) could become 4.4999999999999991 and drop a point. 1e-9 is far above that and far
// below any intended difference in density.
inline constexpr double kCountRoundingTolerance = 1e-9;

// A pose is reachable when its nominal first contact is at travel 0 within this fraction of
// the part's diameter: rounding of p on its edge is ~1e-16 relative, real obstructions are
// whole features away.
inline constexpr double kReachTolerance = 1e-9;

struct CandidateParams {
  double filter_fraction = 0.0;  // d_C as a fraction of r_max; 0 = collinear merge only
  double density = 1.5;          // rho: contact points per mean S_C edge length
  std::vector<double> angles;    // Phi, radians, each in (-pi/2, pi/2)
  bool both_sides_at_zero = false;  // at phi = 0 (flush jaw) emit the jaw on both sides
  // > 0: keep only poses a jaw of this width (part units) can take, i.e. whose sweep from
  // infinity onto the nominal S_0 first touches at p (|travel| <= kReachTolerance * diameter).
  // Drops the contact points inside a U-channel's slot, behind a step or deep in a notch: such
  // a pose's jaw lands on another feature, so its label (contact point, edge) would be false
  // and it would duplicate the pose that really grasps there. 0 keeps every pose.
  double reachable_width = 0;
};

// The limit applies to what is evaluated: the candidates kept after the reachability filter
// (a 40-vertex part with reachability loses ~2/3 of its raw poses; a limit on raw poses capped
// it near 70,000 real candidates). Raw poses cost one f_C on S_0 each and are not stored, so
// they get their own, looser guard on generation time only.
inline constexpr std::size_t kRawPosesPerCandidate = 16;
struct CandidateLimits {
  std::size_t max_candidates = 200000;  // candidates kept (after the reachability filter)
  // Poses examined before the reachability filter; 0 means kRawPosesPerCandidate *
  // max_candidates. Exceeding it is RESOURCE_EXHAUSTED naming "candidates" and this limit.
  std::size_t max_raw_poses = 0;
  std::size_t RawPoseLimit() const {
    return max_raw_poses > 0 ? max_raw_poses : kRawPosesPerCandidate * max_candidates;
  }
};

// `count` angles evenly spaced over [-range, range] radians (count odd, so 0 is included;
// count 1 gives {0}).
std::vector<double> EvenAngles(int count, double range);

// The filtered shape S_C as vertex indices into S_0 (a CCW subsequence of its vertices), per
// the polygon RDP extension: open at each edge, RDP with distance d (part units), close, keep
// the result with the fewest vertices (ties: smaller max deviation, then lower edge index).
// Each opening's farthest-point scans are answered by branch and bound on a bounding-box tree
// (O(log n) typical per split instead of O(n)): 4,096 vertices in milliseconds instead of
// ~0.5 s (docs/results.md).
std::vector<int> FilterPolygonRdp(const Polygon& outline, double d);
// The same filter by plain linear scans (the implementation before issue 9), the reference
// FilterPolygonRdp is tested against for identical output (tests/core/candidates_test.cc).
std::vector<int> FilterPolygonRdpReference(const Polygon& outline, double d);

// All candidate grasps, in a deterministic order (by S_C edge, contact point, angle, then side
// +1 before -1). The model (docs/model.md repeats it):
//   - S_C = FilterPolygonRdp(outline, filter_fraction * r_max).
//   - S_C edge j gets count_j = max(1, round(density * len_j / mean S_C edge length)) contact
//     points (halves round up, with kCountRoundingTolerance of slack). Point k in [0, count_j) lies at arc-length
//     fraction (k + 1/2) / count_j of the stretch of S_0 that edge j replaced (cell centres:
//     evenly spaced, strictly inside, every point stands for an equal share of the edge). A
//     point landing exactly on an S_0 vertex belongs to the edge starting there.
//   - Approach: a_P = the inward normal of S_C edge j rotated CLOCKWISE by phi.
//   - Side: the jaw extends to the side where it tilts away from the S_0 edge it touches,
//     i.e. side = -sign(LeftPerp(a_P) . n_edge) with n_edge that edge's inward normal, so the
//     jaw corner is what touches p_P. When the jaw is flush (|.| <= kFlushTolerance, which is
//     phi = 0 whenever d_C = 0): side +1 (the paper's "left" at phi = 0), and also -1 when
//     both_sides_at_zero. On the paper's edge frame this gives side -1 for phi > 0, +1 for
//     phi < 0.
//   - Poses a jaw from infinity cannot take (inside a U-channel's slot, where the arms are hit
//     first) are dropped when params.reachable_width > 0 (ResolveJob sets it to the gripper
//     width): the reachability rule is f_C itself on the nominal part. With 0 they are kept,
//     and f_C reports whatever they really hit first on every perturbation.
// Errors name "candidates.density", "candidates.angles[i]", "candidates.filter" and the value,
// or RESOURCE_EXHAUSTED naming "candidates", the limit and the count: the exact number of
// reachable candidates when more than max_candidates are kept, or the raw poses (at least)
// when more than limits.RawPoseLimit() would be examined.
Result<std::vector<Grasp>> GenerateCandidates(const Part& part, const CandidateParams& params,
                                              const CandidateLimits& limits = {});

}  // namespace tolgrasp
