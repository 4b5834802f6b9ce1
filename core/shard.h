// The one entry point every executor calls: evaluate a set of candidate grasps on the
// perturbation indices [begin, end) of a job and return integer success counts. The local
// planner calls it on all shards in-process; a worker calls it on the shard in its request.
// Counts are integers reduced by addition, so any split gives bit-identical totals.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "core/grasp.h"
#include "core/gripper.h"
#include "core/part.h"
#include "core/status.h"
#include "core/tolerance.h"

namespace tolgrasp {

// A fully resolved job: everything needed to evaluate any shard of it.
struct JobModel {
  Part part;
  ToleranceModel tolerance;
  Gripper gripper;
  std::vector<Grasp> candidates;  // G_1, in generation order
  std::uint64_t seed = 1;
};

// Zero-tolerance jobs: for every candidate, whether it sits on a closure or push boundary of
// the (unperturbed) part, OnBoundary on perturbation 0. All false for a toleranced job (its
// perturbed parts meet a boundary with probability zero) or if perturbation 0 is rejected.
std::vector<bool> BoundaryCandidates(const JobModel& job);

struct IndexRange {
  std::uint64_t begin = 0;
  std::uint64_t end = 0;
  std::uint64_t size() const { return end - begin; }
};

struct ShardCounts {
  std::vector<std::uint64_t> successes;  // parallel to the active list
  std::uint64_t evaluated = 0;           // perturbations evaluated (rejected ones included)
  std::uint64_t rejected = 0;            // of those, invalid samples (failures for all)

  // this += other. REQUIRES: same active list (same successes.size()); a default-constructed
  // ShardCounts adopts other's size. Throws std::invalid_argument on a size mismatch.
  void Add(const ShardCounts& other);
};

// Evaluates candidates `active` (indices into job.candidates) on perturbations `range` using
// `threads` threads (>= 1; the result does not depend on it). `cancel`, if given, is polled
// between perturbations; on cancellation returns FAILED_PRECONDITION "cancelled".
// `progress`, if given, is called (from any thread, serialised) with perturbations done so far.
// Errors: INVALID_ARGUMENT naming "active[i]" for an out-of-range index, "range" (begin >
// end), "threads", or the tolerance / gripper field that fails validation; INTERNAL if the
// evaluator throws. Threads claim blocks of a few consecutive perturbations from a shared
// counter, each with its own GraspEvaluator and counts, summed at the end. Rejected
// perturbations (PerturbationStatus != kValid) count in `evaluated` and `rejected` and are a
// failure for every active grasp. Cancellation is honoured within one perturbation per thread.
// Zero tolerance (job.tolerance.IsZero()): a grasp on a closure or push boundary of the
// nominal part (OnBoundary, core/grasp_evaluator.h) counts as a failure on every perturbation.
Result<ShardCounts> EvaluateShard(const JobModel& job, IndexRange range,
                                  std::span<const std::uint32_t> active, int threads,
                                  const std::atomic<bool>* cancel = nullptr,
                                  const std::function<void(std::uint64_t)>& progress = {});

}  // namespace tolgrasp
