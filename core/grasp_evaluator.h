// f_gamma (Section III-D): does grasp g achieve a conservative-slip push grasp with force
// closure on a perturbed part? f_gamma(g) = 1 iff f_C finds a contact, the push f_alpha
// succeeds, and closure f_beta holds at EVERY placement t in the push's range [t_lo, t_hi].
// Two implementations that must agree exactly:
//   - GraspSucceedsReference: per-grasp brute force (f_C, f_alpha, then f_beta evaluated
//     directly -- ClosureGeometry::ClosureAt, slip by brute force -- at t_lo, t_hi and every
//     breakpoint and midpoint between them; closure is constant between breakpoints);
//   - GraspEvaluator: the fast path, computing closure once per (perturbation, edge) as a set
//     of placement intervals (core/closure_intervals.h, the paper's T_q,psi; built lazily,
//     piece by piece as grasps' ranges touch them, and memoised for the perturbation) and
//     testing every grasp's range against it. Jaws not flush on an edge (edge == -1) are
//     evaluated directly the first time their exact line and contact section is met, and
//     cached like an edge from the second time on, in a small round-robin set.
// Tested against each other on >= 100,000 random (part, perturbation, grasp) triples
// (tests/core/grasp_evaluator_test.cc).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/aligned_jaw.h"
#include "core/closure.h"
#include "core/closure_intervals.h"
#include "core/first_contact.h"
#include "core/grasp.h"
#include "core/boundary_boxes.h"
#include "core/gripper.h"
#include "core/perturbation.h"
#include "core/push.h"

namespace tolgrasp {

bool GraspSucceedsReference(const PerturbedPart& part, const Grasp& grasp,
                            const Gripper& gripper);

// Everything that happened to one grasp on one perturbation (`tolgrasp explain`).
struct GraspTrace {
  enum class Stage { kFirstContact, kPush, kClosure, kSuccess };
  using ClosureSample = tolgrasp::ClosureSample;
  FirstContact first_contact;          // f_C
  PushOutcome push;                    // f_alpha: ok/failure, slip, jaw (line, contact
                                       // section, placement range [t_lo, t_hi])
  std::vector<ClosureSample> closure;  // f_beta at every tested placement, increasing t
                                       // (t_lo, breakpoints and midpoints, t_hi)
  int failing_sample = -1;             // first sample that did not close, -1 if none
  Stage stage = Stage::kFirstContact;  // where the grasp stopped (kSuccess if it closed)
  bool success = false;                // f_gamma
  std::string verdict;                 // one line, e.g. "push failed: rotates_away"
};
const char* ToString(GraspTrace::Stage stage);

// The reference by construction: GraspSucceedsReference(...) == ExplainGrasp(...).success.
GraspTrace ExplainGrasp(const PerturbedPart& part, const Grasp& grasp, const Gripper& gripper);

// Boundary grasps (docs/model.md "Boundary grasps"; 2f). On a part without tolerance every
// perturbation is the nominal part and a grasp sitting exactly on a closure or push boundary
// (a band end level with an edge, a jaw-2 corner on a section end, C's foot on a support end)
// gets its verdict from ties. A grasp is on a boundary iff f_gamma (the reference) differs
// between `part` and at least one of these perturbations of size delta = kBoundaryShift * w:
//   - the jaw pose shifted by +delta and by -delta along the jaw face (d_P);
//   - the approach direction turned by +delta / w and by -delta / w rad about the corner p_P;
//   - four fixed offsets of the part: every vertex and C moved by delta in directions given by
//     a fixed low-discrepancy sequence (the same for every job, so the flag is deterministic).
// delta = 2e-9 w: twice the model's tie margins (kCoverageTol, kSectionTol, kObstructionTol,
// 1e-9 w), so a quantity exactly on its threshold is carried past the margin either way. The
// planner counts a boundary grasp as a failure on a zero-tolerance job (conservative).
inline constexpr double kBoundaryShift = 2e-9;
bool OnBoundary(const PerturbedPart& part, const Grasp& grasp, const Gripper& gripper);

// Not thread-safe: one evaluator per thread. Reset() per perturbation (O(n) for the boundary
// boxes below; the per-edge closure caches are invalidated by a generation counter and keep
// their storage, so steady state allocates nothing), then ask for any number of grasps. REQUIRES: the part passed to
// Reset outlives the calls to Succeeds; gripper valid (ValidateGripper).
//
// Per perturbation, Reset also builds the part's BoundaryBoxes (core/boundary_boxes.h; parts
// of >= BoundaryBoxes::kMinVertices vertices): f_C and the push's searches then visit only the
// boundary chunks that can matter to each grasp, with answers bit-identical to the walks.
class GraspEvaluator {
 public:
  // boundary_boxes = false: f_C and the push by their O(n) walks for every grasp (the code
  // before issue 9 section 2, kept for benchmarks and tests; answers are identical).
  explicit GraspEvaluator(const Gripper& gripper, bool boundary_boxes = true);
  void Reset(const PerturbedPart& part);
  bool Succeeds(const Grasp& grasp);
  // f_C as Succeeds computes it (== FindFirstContact(part.v_P, grasp, gripper.width)).
  FirstContact FirstContactOf(const Grasp& grasp);

  // Counters since construction (for benchmarks and tests): closure interval sets prepared
  // (per edge and per repeated edge == -1 line), and jaws whose closure was evaluated directly
  // (first sight of an edge == -1 line, or a jaw on an edge whose line or contact section
  // differs from the one cached for that edge -- not expected, the push derives both from
  // the edge alone).
  std::uint64_t intervals_built() const { return intervals_built_; }
  std::uint64_t direct_evaluations() const { return direct_evaluations_; }
  // Perturbations whose boundary boxes were built (Reset on a part of >= kMinVertices).
  std::uint64_t boxes_built() const { return boxes_built_; }

 private:
  struct EdgeCache {
    std::uint64_t generation = 0;  // valid iff == generation_
    AlignedJaw key;                // line and contact section the intervals were built for
    ClosureGeometry geometry;      // the part seen from that line (owned: queried lazily)
    ClosureIntervals intervals;
    bool prepared = true;          // two-vertex lines: intervals prepared (else only seen)
  };
  bool ClosesDirectly(const AlignedJaw& jaw);

  Gripper gripper_;
  bool use_boxes_ = true;
  bool boxes_ready_ = false;  // boxes_ built for part_
  BoundaryBoxes boxes_;
  std::uint64_t boxes_built_ = 0;
  const PerturbedPart* part_ = nullptr;
  std::uint64_t generation_ = 0;
  std::vector<EdgeCache> edge_cache_;  // indexed by edge of the perturbed polygon
  // Lines with edge == -1: kVertexLineSlots entries, replaced round robin. The size only
  // trades lookup cost (a linear scan) against re-preparation; answers are exact either way.
  static constexpr std::size_t kVertexLineSlots = 16;
  std::vector<EdgeCache> vertex_line_cache_;
  std::size_t vertex_line_next_ = 0;
  ClosureGeometry geometry_;           // scratch for direct evaluations
  std::vector<double> points_, scratch_;
  std::uint64_t intervals_built_ = 0;
  std::uint64_t direct_evaluations_ = 0;
};

}  // namespace tolgrasp
