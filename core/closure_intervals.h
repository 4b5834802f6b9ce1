// The fast path of f_beta: for one aligned line (a perturbation and an edge), the set of jaw
// placements t at which closure holds, as sorted disjoint intervals with explicit endpoint
// status (the paper's T_q,psi,1). A push's placement range [t_lo, t_hi] closes iff it lies
// inside one interval.
//
// Construction (O(n) breakpoints, O(n) per static evaluation, so O(n^2) per line): the
// placement domain [contact_lo - w, contact_hi] (closure needs C(t) non-empty) is cut at every
// breakpoint of ClosureGeometry::Breakpoints into pieces: the breakpoints themselves (points)
// and the open ranges between them, inside which the static outcome is constant (evaluated at
// the midpoint). Slip candidates are resolved on the piece list: a piece with a steep corner at
// the left (right) end of the band closes iff the run of pieces with that same single corner
// reaches, without a gap, the piece just before (after) the slide's target placement t' --
// which is itself a breakpoint (t' = s(v_end) or s(v_end) - w) -- and the static outcome at t'
// closes. Consecutive closing pieces merge into intervals; an interval starting or ending at a
// point piece is closed there, at an open piece it is open.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/closure.h"

namespace tolgrasp {

struct ClosureInterval {
  double lo = 0, hi = 0;  // placements t, part units along the jaw line
  bool lo_closed = true, hi_closed = true;
};

// Reusable: Build() keeps its storage, so steady-state use does not allocate.
class ClosureIntervals {
 public:
  void Build(const ClosureGeometry& geometry);
  // True iff every t in [t_lo, t_hi] closes. REQUIRES: t_lo <= t_hi.
  bool Contains(double t_lo, double t_hi) const;
  std::span<const ClosureInterval> intervals() const { return intervals_; }

 private:
  std::vector<ClosureInterval> intervals_;
  std::vector<double> points_, scratch_;
  std::vector<ClosureOutcome> pieces_;  // piece 2k: point k; piece 2k+1: (point k, point k+1)
  std::vector<std::uint8_t> closes_;
  std::vector<int> run_first_, run_last_;
};

}  // namespace tolgrasp
