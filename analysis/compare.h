// `tolgrasp compare`: nominal vs toleranced planning (Section V-B, the paper's "42% drop").
// A planner that ignores shape uncertainty plans the nominal part (zero tolerance, where every
// grasp either closes or not) and takes its best grasp; many grasps tie there. This study
// plans the part both ways on the same candidates and measures the nominal choice under the
// part's real tolerance, on the same perturbations [0, N) as the robust plan:
//   nominal_best  the nominal plan's g* (the lowest index among the tied), its Q under tolerance
//   robust_best   the toleranced plan's g*, its Q on [0, N) (= Q* for a non-adaptive plan)
//   drop          1 - nominal_best.q / robust_best.q, and the same for the median and the worst
//                 of the tied set (a planner ignoring uncertainty may pick any of them).
#pragma once

#include "analysis/job_runner.h"

namespace tolgrasp::analysis {

struct CompareOutput {
  v1::CompareResult result;
  v1::PlanResult robust_plan;      // the toleranced plan as `tolgrasp plan` gives it
  v1::PlanResult nominal_plan;     // the zero-tolerance plan (one perturbation: all equal)
  v1::PlanResult tied_evaluation;  // the tied grasps (+ the robust best) on [0, N)
};

// The base job with zero tolerance and the nominal centre of mass (the file's, or the
// outline's centroid with com_at_centroid), one perturbation.
v1::JobSpec NominalJob(const ResolvedJob& base);

// Errors: the base job's (field-named), or the runner's.
Result<CompareOutput> RunCompare(const v1::JobSpec& base, JobRunner& runner);

}  // namespace tolgrasp::analysis
