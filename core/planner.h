// The local planner (Algorithm 2 in one process): drives an AdaptivePlan with EvaluateShard on
// all local cores. The coordinator drives the same AdaptivePlan with shards on workers.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>

#include "core/adaptive_plan.h"
#include "core/shard.h"
#include "core/status.h"

namespace tolgrasp {

// During the selection: perturbations of [0, N). During the confirmation unit
// (confirmation = true): perturbations of that unit, total = its size C, active = its
// candidates, q_star = the selection's.
struct PlanProgress {
  std::uint32_t round = 0;
  std::uint64_t perturbations_done = 0;
  std::uint64_t perturbations_total = 0;
  std::size_t active = 0;
  double q_star = 0;
  bool confirmation = false;
};

struct LocalPlanOptions {
  int threads = 1;                                   // >= 1
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(const PlanProgress&)> progress;  // called often, from the caller's thread
};

struct LocalPlanOutput {
  PlanSummary summary;
  double wall_time_seconds = 0;
};

// Units come from AdaptivePlan::Next() and are evaluated with EvaluateShard on
// options.threads threads; the summary is bit-identical for any thread count (and equal to
// any sharding of the same units, see tests/core/determinism_test.cc). Errors: the schedule's
// (ValidateSchedule), "candidates" when there are none, "threads", EvaluateShard's, or
// FAILED_PRECONDITION "cancelled".
Result<LocalPlanOutput> PlanLocal(const JobModel& job, const ScheduleOptions& schedule,
                                  const LocalPlanOptions& options);

}  // namespace tolgrasp
