// Force closure f_beta (Section IV-A3, Fig. 6; MECHANICS.md section 5): once jaw 1 has been
// aligned on a line of the perturbed part (core/aligned_jaw.h), does jaw 2, closing from the far
// side over the same lateral band, complete force closure?
//
// Line coordinates. For the aligned line { o_P + s u_P } with squeeze direction n_P =
// LeftPerp(u_P), a point p_P of the part has lateral coordinate s = (p_P - o_P) . u_P and height
// h = (p_P - o_P) . n_P above jaw 1 (part units). For a placement t jaw 1 covers s in [t, t + w]
// (w = gripper width) and touches the part on its contact section
//   C(t) = [contact_lo, contact_hi] intersected with [t, t + w].
// Jaw 2 is parallel to jaw 1, covers the same band [t, t + w] and closes along -n_P.
//
// The model, decision by decision (every rule below errs toward "no closure": Q is a lower bound):
//
//  J2-contact. The part is a solid; jaw 2 first touches the points of the part with s in the
//    closed band [t, t + w] of greatest height H(t). H(t) is attained at a vertex with s in the
//    band, or where an edge crosses a band end s = t or s = t + w strictly inside the edge (jaw 2's
//    corner on that edge). Heights are compared exactly; every candidate whose height equals H is
//    a contact (ties have measure zero except in hand-built parts).
//  Flush. An edge whose height changes by at most kFlushSlope per unit of s is parallel to the jaws.
//    A contact on a flush edge (corner on it, or a vertex at either end of it) is a flush contact:
//    jaw 2 lies on the edge's whole projection within the band.
//  Support. If C(t) is empty (t outside [contact_lo - w, contact_hi]) jaw 1 does not touch the
//    part inside the band and nothing closes.
//  Rule 1, friction closure. (a) Corner on a non-flush edge whose outward normal is within
//    atan(mu) of n_P, i.e. |dh| <= mu |ds| along the edge (the default model: within
//    (1 - kFrictionMargin) mu), and the squeeze line through the
//    corner (s = t or t + w) meets C(t), i.e. contact_lo <= s <= contact_hi. (b) Flush contact:
//    the flush section's projection (within the band) overlaps C(t) in at least one point; the
//    two jaws then press along collinear, opposite lines, which closes even with mu = 0.
//  Rule 2, convex-vertex closure. A contact at a strictly convex vertex (cross product of its
//    edges > 0; near-collinear but strictly convex counts, collinear or reflex does not) whose
//    foot s lies in C(t): jaw 2's force along -n_P and jaw 1's along +n_P are collinear. This
//    holds also for a vertex exactly at a band end (jaw 2's corner on the vertex). A vertex whose
//    foot is outside C(t) would turn the part: failure, whatever mu (conservative: the friction
//    cone would allow a small offset, we do not use it).
//  Several contacts (ties): closure if any one contact satisfies rule 1 or 2 (the paper: "there
//    need be only one successful contact point").
//  Rule 3, slip closure. Only when the single contact is jaw 2's corner at a band end on an edge
//    too steep for friction (|dh| > mu |ds|). The squeeze drives the corner downhill along the
//    edge, which is toward the band's interior (the edge is the highest point of the band, so it
//    descends into it). We model the slide as a relative translation of the gripper along the
//    jaw line while jaw 1 stays flush on its line: the corner follows the edge to its lower end
//    vertex v_end, which it reaches at the placement t' = s(v_end) (corner at the left end) or
//    t' = s(v_end) - w (right end), independent of the starting t. Slip closure holds iff
//      (a) for every placement tau between t (inclusive) and t' (exclusive) the single contact is
//          still that corner on that edge (otherwise another feature is reached first: the
//          configuration is unknown, failure), and
//      (b) the configuration at t' (jaw 2's corner on v_end) satisfies rule 1 or 2 evaluated as
//          above at placement t'. No chains of slides (conservative).
//    Sliding does not re-check that jaw 1 still covers the centre of mass: closure is a force
//    question, and jaw 1's contact section C(t') is recomputed at the new placement.
//  Rule 3 end at a non-convex vertex (MECHANICS.md section 5 item 3). A contact at a reflex (or
//    collinear) vertex v exactly at a band end is jaw 2's corner resting against the adjacent
//    edge E' of v that runs into the band (the slid edge runs out of it): judged by rule 1 on
//    E' (|dh| <= mu |ds| along E' and v's foot in C(t)). A steep E' would restart the slide
//    (no chains): failure. Both models (the paper: the corner may "come into contact with an
//    adjacent edge, and this configuration produces valid force closure" -- a condition on
//    that configuration, which is rule 1 on E').
//  Rule 3 force balance (MechanicsModel::kDefault only; MECHANICS.md section 5 item 3; issue 7,
//    docs/model.md "Rule 2b"). While jaw 2's corner slides its force lies on its friction
//    cone's edge about the slid edge's normal, tilted by alpha - atan(mu) from the squeeze
//    direction towards the band's outside, so its line meets jaw 1's line outside the band and
//    misses C(t): sideways translation is never an equilibrium and the part tips about jaw 1's
//    contact end. Where the tip ends depends on features beyond the slid edge that the model
//    does not follow; in MuJoCo (bench/slip_sweep.cc, alpha x mu x geometry) it ended held or
//    not held on both sides of every candidate angle limit (atan(mu) < alpha <= 2 atan(mu)
//    included). So the default credits no slip closure: every steep corner fails at once
//    (slip_tips), whatever alpha and jaw 1's support. kPaper: translation, no limit.
//
// Closure is piecewise constant in t between breakpoints (ClosureGeometry::Breakpoints):
//  band ends crossing vertex projections (t = s_i, t = s_i - w), band ends crossing the contact
//  section's ends (t = contact_lo, contact_hi, contact_lo - w, contact_hi - w) and, between those,
//  the placements where the highest of {left-end edge, right-end edge, highest vertex inside}
//  changes (at most three per sub-range, as the three heights are linear in t there; an edge's
//  crossover with its own endpoint is the endpoint's projection, already a breakpoint, and is
//  not computed again -- a rounding-shifted copy would create a spurious sliver piece).
//  Points are evaluated as such, so endpoint status (closed/open) is exact: a placement on a
//  breakpoint gets the outcome at the breakpoint, not that of either neighbouring piece.
// Numerics (ties, docs/model.md "Ties"): heights are compared exactly (the outcome is constant
//  on each open piece up to rounding within ~1e-16 relative of a computed breakpoint). Band
//  membership is decided against t with the very expressions that define the breakpoints
//  (s_i >= t at the left end, s_i - w <= t at the right end, an edge's crossing at the right
//  end by lo - w < t < hi - w), so a placement computed as a breakpoint (a slide's target
//  t' = s(v_end) - w) sees the vertex in the band whatever the rounding of t' + w. Jaw 1's
//  contact section is widened by kSectionTol * w at both ends: its ends come from geometry
//  (a far-end support lies exactly w from the corner) and a closed end must not be lost to the
//  last bit. The other tolerances are kFlushSlope and kMinSqueezeHeight below.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/aligned_jaw.h"
#include "core/gripper.h"
#include "core/perturbation.h"
#include "core/vec2.h"

namespace tolgrasp {

// An edge whose height along the jaw line changes by at most this much per unit of lateral
// travel is treated as parallel to the jaws (flush). 1e-9 rad of tilt: far above double rounding
// of h for coordinates up to 1e6 part units (~1e-16 relative, so a rotated hand-built rectangle's
// top edge stays flush), far below any manufacturing tolerance (over a 1000-unit edge it is a
// 1e-6-unit height difference, which any jaw compliance closes).
inline constexpr double kFlushSlope = 1e-9;

// Jaw 2 must touch the part strictly above jaw 1's line: a contact at height <= this times w
// (e.g. a wedge's tip after jaw 2 slid down its flank to jaw 1) means the jaws meet with the
// part squeezed out between them, which no rule may credit, whatever mu. 1e-9 w is the scale of
// the push's coverage margin (kCoverageTol): far above rounding, far below any real part.
inline constexpr double kMinSqueezeHeight = 1e-9;

// Jaw 1's contact section [contact_lo, contact_hi] is widened by this times w at both ends
// before closure is judged. Its ends are computed from geometry, and structural ties with them
// are common: a jaw resting on a corner and its far end has contact_hi exactly w from the
// corner, so jaw 2's corner at the band's far end lies exactly on the section's end (the
// review's tee: 21.0005 stored as 21.000499999999995 failed friction_line_misses_support and
// broke scale invariance, 691 vs 681 successes of 2,000). The model's section is closed, so
// such a tie closes. 1e-9 w: far above the rounding of the projections (~1e-16 relative, at
// coordinates up to 1e6 w), far below any manufacturing tolerance; a non-structural
// configuration falls inside the margin with probability ~1e-9 w / sigma.
inline constexpr double kSectionTol = 1e-9;

// Default model only (issue 7, docs/model.md "Friction margin"): rule 1's corner-on-edge test
// is |dh| <= (1 - kFrictionMargin) mu |ds|. Force closure at a fixed squeeze F resists only
// wrenches up to its margin times F; a corner exactly on its cone's edge has none. With jaw 2's
// squeeze F fixed and the edge's slope x = |dh / ds| = tan(beta), the lateral force jaw 2's
// corner can take in the bad direction is F tan(atan(mu) - beta) = F (mu - x) / (1 + mu x); at
// x = (1 - kFrictionMargin) mu that is 0.05 mu F / (1 + 0.95 mu^2): 0.034 mu F at mu = 0.7,
// less than the simulation's lateral hold test (0.05 mu F, of which jaw 2 carries at most
// all). So 0.05 is not derived from that test: it is calibrated (the MuJoCo validation,
// docs/results.md "Validation in MuJoCo"); changing it means re-validating. The paper model
// uses |dh| <= mu |ds|.
inline constexpr double kFrictionMargin = 0.05;

enum class ClosureMode : std::uint8_t { kNone, kFriction, kConvexVertex, kSlip };
const char* ToString(ClosureMode mode);

enum class ClosureFailure : std::uint8_t {
  kNone,
  kNoJawOneSupport,            // C(t) is empty: jaw 1 does not touch the part inside the band
  kNoJawTwoContact,            // no part inside the band (only for jaws far off the part)
  kFrictionLineMissesSupport,  // friction-eligible contact, squeeze line misses C(t)
  kVertexNotOpposite,          // vertex contact whose foot is outside C(t)
  kVertexNotConvex,            // vertex contact at a collinear or reflex vertex, not flush
  kSlipBlocked,                // steep corner whose slide reaches another feature first
  kSlipEndFails,               // the slide's end configuration satisfies neither rule 1 nor 2
  kSteepTie,                   // a steep corner tied with another contact: no rule applies
  kSqueezedOut,                // jaw 2's contact lies on jaw 1's line (height <= kMinSqueezeHeight
                               // * w): nothing of the part is between the jaws, it slips out
  kSlipTips,                   // default model: a steep corner (no slip closure); the part
                               // tips about jaw 1's contact end instead of sliding into closure
};
const char* ToString(ClosureFailure failure);

enum class JawTwoContactKind : std::uint8_t { kNone, kVertex, kCornerOnEdge, kFlushEdge };
const char* ToString(JawTwoContactKind kind);

// Where jaw 2 touches the part at one placement.
struct JawTwoContact {
  JawTwoContactKind kind = JawTwoContactKind::kNone;
  int feature = -1;   // vertex index (kVertex) or edge index (kCornerOnEdge, kFlushEdge)
  int band_end = 0;   // kCornerOnEdge: -1 at s = t, +1 at s = t + w; 0 otherwise
  double s = 0;       // line coordinates of the contact point (for a flush edge: the point
  double h = 0;       // that attained H, a vertex or a corner)
  Vec2 p_P = Vec2::Zero();  // the same point in the part frame
};

// f_beta at one placement t.
struct ClosureOutcome {
  ClosureMode mode = ClosureMode::kNone;
  ClosureFailure failure = ClosureFailure::kNone;  // kNone iff mode != kNone
  JawTwoContact contact;   // the contact that closed, or the first contact examined
  int contact_count = 0;   // contacts tied at the greatest height
  // Slip (mode kSlip, or failure kSlipBlocked / kSlipEndFails): where the slide ends.
  double slip_end_t = 0;
  JawTwoContact slip_end_contact;
  ClosureMode slip_end_mode = ClosureMode::kNone;
  ClosureFailure slip_end_failure = ClosureFailure::kNone;

  bool ok() const { return mode != ClosureMode::kNone; }
};

// The part seen from one aligned jaw line: vertex projections and per-edge classes. Built once
// per (perturbation, line); evaluations are O(n). Reusable: Reset() keeps its storage.
// Not thread-safe, not even its const methods (they share working storage).
class ClosureGeometry {
 public:
  // REQUIRES: v_P simple and CCW (n >= 3), |jaw.u_P| = 1, gripper.width > 0, gripper.mu >= 0;
  // v_P outlives every later call (it is referenced, not copied).
  void Reset(std::span<const Vec2> v_P, const AlignedJaw& jaw, const Gripper& gripper);

  // Rules 1 and 2 only. A single steep corner comes back with mode kNone, failure kNone and
  // contact.kind kCornerOnEdge: a slip candidate, resolved by ClosureAt or ClosureIntervals.
  ClosureOutcome StaticClosureAt(double t) const;
  // Full f_beta at t, slip by brute force (static evaluation at every breakpoint and midpoint of
  // the slide). The reference.
  ClosureOutcome ClosureAt(double t) const;

  // Appends to *out, sorted and without duplicates, every breakpoint strictly inside (a, b)
  // (see the file comment). Uses *scratch as working storage.
  void Breakpoints(double a, double b, std::vector<double>* out,
                   std::vector<double>* scratch) const;
  // Only the vertex-projection and contact-section breakpoints inside (a, b), appended sorted
  // and unique; the height crossovers come per sub-range from SubrangeCrossovers.
  void SectionBreakpoints(double a, double b, std::vector<double>* out) const;

  // One O(n) pass at placement t: the tied highest contacts, the highest edge crossing each
  // band end and the three highest vertices inside the band.
  struct Scan;
  void ScanAt(double t, Scan* scan) const;
  // Static outcome (as StaticClosureAt) from a scan at t. REQUIRES: scan made at t.
  ClosureOutcome JudgeScan(const Scan& scan, double t) const;
  // For a scan at a point of an open sub-range (x, y) between consecutive SectionBreakpoints
  // (where the band-end edges and the vertices inside the band are fixed): the placements in
  // (x, y) where the highest of {left-end edge, right-end edge, highest vertex} changes (at most
  // three, appended unsorted).
  void SubrangeCrossovers(const Scan& scan, double x, double y, std::vector<double>* out) const;

  // The placement reached by the slide of a slip-candidate contact (see rule 3).
  double SlipTarget(const JawTwoContact& corner) const;
  // True when two static outcomes have the same single steep corner (same edge, same end).
  static bool SameSlipCandidate(const ClosureOutcome& a, const ClosureOutcome& b);
  static bool IsSlipCandidate(const ClosureOutcome& o) {
    return o.mode == ClosureMode::kNone && o.failure == ClosureFailure::kNone &&
           o.contact.kind == JawTwoContactKind::kCornerOnEdge;
  }

  double domain_lo() const { return contact_lo_ - width_; }  // C(t) non-empty iff t in
  double domain_hi() const { return contact_hi_; }           // [domain_lo, domain_hi]
  std::size_t size() const { return s_.size(); }

 private:
  enum class EdgeClass : std::uint8_t { kVertical, kFlush, kFriction, kSteep };
  struct Candidate {
    JawTwoContactKind kind;  // kVertex or kCornerOnEdge (flush is decided afterwards)
    int feature;
    int band_end;
    double s, h;
  };
  // An edge that can meet the band for some placement in the domain, in line coordinates:
  // height h0 + slope * (s - s0) over s in [lo, hi].
  struct EdgeLine {
    double lo, hi, s0, h0, slope;
    int index;
  };
  // Exact ties beyond this many contacts are dropped, which can only lose a closing contact
  // (conservative). Hand-built parts tie at most 4 (a rectangle's top: two vertices, two
  // corners); perturbed parts tie with probability zero.
  static constexpr std::size_t kMaxTies = 6;

 public:
  struct Scan {
    std::array<Candidate, kMaxTies> contacts;
    int count = 0;
    int top_edge[2] = {-1, -1};  // into edges_; [0]: at s = t, [1]: at s = t + w
    int top_vertex[3] = {-1, -1, -1};  // three highest vertices in the band, highest first
    double top_vertex_h[3] = {0, 0, 0};
  };

 private:
  ClosureOutcome Judge(const Candidate& c, double t) const;  // rules 1, 2 for one contact
  bool StrictlyConvex(std::size_t vertex) const;             // cross of its edges > 0
  EdgeClass ClassOf(std::size_t edge) const;                 // against this line and mu
  bool FlushOverlaps(int edge, double t) const;
  // The squeeze line at band end `band_end` (-1: s = t, +1: s = t + w) meets C(t).
  bool BandEndOnSection(int band_end, double t) const;
  Vec2 PointAt(double s, double h) const { return o_P_ + s * u_P_ + h * n_P_; }
  std::size_t next(std::size_t i) const { return i + 1 == s_.size() ? 0 : i + 1; }
  std::size_t prev(std::size_t i) const { return i == 0 ? s_.size() - 1 : i - 1; }

  std::vector<double> s_, h_;           // vertex i in line coordinates
  std::span<const Vec2> v_P_;           // the part (not owned)
  // Features that can lie in the band for a placement in the domain (s within
  // [domain_lo, domain_hi + w]); the others can never be jaw 2's contact.
  std::vector<int> near_vertices_;
  std::vector<EdgeLine> edges_;         // non-vertical near edges
  Vec2 o_P_ = Vec2::Zero(), u_P_ = Vec2::UnitX(), n_P_ = Vec2::UnitY();
  // contact_lo_/hi_: jaw 1's section widened by kSectionTol * w at both ends.
  double contact_lo_ = 0, contact_hi_ = 0, width_ = 0;
  double friction_slope_ = 0;  // rule 1's |dh| / |ds| limit: mu (kPaper), (1 - margin) mu
  bool slip_closure_ = false;  // rule 3 applies (kPaper); kDefault: steep corners fail (slip_tips)
  // Working storage of ClosureAt's slide check, kept so steady-state use does not allocate.
  // This makes concurrent const calls on one object unsafe: one ClosureGeometry per thread.
  mutable std::vector<double> slide_points_, slide_scratch_;
};

// One tested placement of a range (jaw 1 covers [t, t + w] on the jaw's line).
struct ClosureSample {
  double t = 0;
  ClosureOutcome closure;  // mode or failure, jaw-2 contact, slip end
};

// Closure over a whole placement range [t_lo, t_hi] by direct evaluation (ClosureAt) at t_lo,
// t_hi and every breakpoint and midpoint between them: the reference's method. Appends every
// tested sample to *samples when given (and then tests them all); stops at the first failure
// when `samples` is null. *points and *scratch are working storage.
bool ClosureHoldsOverRange(const ClosureGeometry& geometry, double t_lo, double t_hi,
                           std::vector<ClosureSample>* samples, std::vector<double>* points,
                           std::vector<double>* scratch);

// EvaluateClosureAt(part, jaw, t, gripper): the full f_beta at one placement, from scratch.
ClosureOutcome EvaluateClosureAt(const PerturbedPart& part, const AlignedJaw& jaw, double t,
                                 const Gripper& gripper);

}  // namespace tolgrasp
