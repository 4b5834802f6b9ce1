// f_gamma (Section III-D): does grasp g achieve a conservative-slip push grasp with force
// closure on a perturbed part? Two implementations that must agree exactly:
//   - GraspSucceedsReference: per-grasp brute force (f_C, f_alpha, then f_beta evaluated
//     directly at the ends and every breakpoint of the placement range);
//   - GraspEvaluator: the fast path, computing closure once per (perturbation, edge) as a set
//     of placement intervals and testing every grasp's range against it (the paper's T_q,psi).
// Tested against each other on >= 100,000 random (part, perturbation, grasp) triples.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/aligned_jaw.h"
#include "core/grasp.h"
#include "core/gripper.h"
#include "core/perturbation.h"

namespace tolgrasp {

bool GraspSucceedsReference(const PerturbedPart& part, const Grasp& grasp,
                            const Gripper& gripper);

// Not thread-safe: one evaluator per thread. Reset() per perturbation, then ask for any number
// of grasps. REQUIRES: the part passed to Reset outlives the calls to Succeeds.
class GraspEvaluator {
 public:
  explicit GraspEvaluator(const Gripper& gripper);
  void Reset(const PerturbedPart& part);
  bool Succeeds(const Grasp& grasp);

 private:
  Gripper gripper_;
  const PerturbedPart* part_ = nullptr;
  // Per-perturbation caches (closure intervals per edge, ...) live in grasp_evaluator.cc.
};

}  // namespace tolgrasp
