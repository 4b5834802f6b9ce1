// The fast path of f_beta: for one aligned line (a perturbation and an edge), the set of jaw
// placements t at which closure holds (the paper's T_q,psi,1), as a piecewise-constant function
// of t that can be listed as sorted disjoint intervals with explicit endpoint status. A push's
// placement range [t_lo, t_hi] closes iff it lies inside one interval.
//
// Pieces. The placement domain [contact_lo - w, contact_hi] (closure needs C(t) non-empty) is
// cut at the section breakpoints (ClosureGeometry::SectionBreakpoints: vertex projections and
// contact-section ends) into sub-ranges, and each open sub-range at its height crossovers
// (ClosureGeometry::SubrangeCrossovers, at most three). The pieces are the breakpoints
// themselves (points) and the open ranges between consecutive ones; the static outcome is
// constant on each piece (evaluated at the piece's point or midpoint).
// Slip. A piece whose static outcome is a single steep corner at the left (right) band end
// closes iff the pieces from it up to (down to) the slide's target placement t' -- itself a
// section breakpoint, t' = s(v_end) or s(v_end) - w -- all carry that same corner, and the
// static outcome at t' closes (rule 1 or 2). All pieces of such a run share the answer.
// Laziness. Everything is evaluated on demand and memoised: Prepare() costs one sort of the
// O(n) section breakpoints; a sub-range is scanned (O(n)) the first time a query touches it,
// a piece's outcome computed the first time it is needed. A zero-slip query thus costs a few
// O(n) scans the first time and a binary search afterwards; a slip range or a slide touches
// the pieces it spans. The answers are those of a full eager construction (intervals()
// forces it), which the tests compare against direct evaluation.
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

// Reusable: Prepare() keeps its storage, so steady-state use does not allocate.
// REQUIRES: the geometry passed to Prepare outlives the queries and is not Reset meanwhile.
class ClosureIntervals {
 public:
  void Prepare(const ClosureGeometry& geometry);
  // True iff every t in [t_lo, t_hi] closes. REQUIRES: t_lo <= t_hi.
  bool Contains(double t_lo, double t_hi);
  // The whole set, as sorted disjoint maximal intervals (evaluates every piece).
  const std::vector<ClosureInterval>& intervals();

  std::size_t pieces_evaluated() const { return pieces_evaluated_; }

 private:
  // A piece's memoised outcome.
  struct Label {
    bool known = false;
    bool static_ok = false;   // rule 1 or 2 holds on the piece
    std::int8_t closes = -1;  // f_beta on the piece: 1 / 0, -1 while a slip is unresolved
    std::int8_t band_end = 0;
    int slip_edge = -1;       // >= 0: single steep corner on this edge (slip candidate)
    double slip_target = 0;
  };
  static constexpr int kMaxCrossovers = 3;
  struct Sub {  // open sub-range (section_[k], section_[k + 1])
    bool scanned = false;
    int crossings = 0;
    double cross[kMaxCrossovers] = {0, 0, 0};
    Label piece[2 * kMaxCrossovers + 1];  // open, crossover point, open, ...
  };
  struct PieceRef {
    int k;  // section point k (j == -1) or sub-range k
    int j;  // -1: the section point; else the local piece of sub-range k
  };

  Sub& Scanned(int k);
  Label& At(PieceRef p);
  Label& Evaluate(PieceRef p);
  bool Next(PieceRef* p);
  bool Prev(PieceRef* p);
  bool Locate(double t, PieceRef* p);
  bool Closes(PieceRef p);
  Label FromOutcome(const ClosureOutcome& o) const;

  const ClosureGeometry* geometry_ = nullptr;
  std::vector<double> section_;
  std::vector<Label> point_;
  std::vector<Sub> sub_;
  std::vector<double> crossovers_;
  std::vector<PieceRef> run_;
  std::vector<ClosureInterval> intervals_;
  bool intervals_valid_ = false;
  std::size_t pieces_evaluated_ = 0;
};

}  // namespace tolgrasp
