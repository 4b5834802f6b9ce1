// How a study runs its jobs: one small interface with two implementations, so each study is
// written once and runs in-process or on a coordinator with bit-identical results.
//   - LocalJobRunner (here): ResolveJob + PlanLocal on local cores, one job after another.
//   - CoordinatorJobRunner (client/coordinator_runner.h): submits the whole batch at once in
//     synchronous collection, so the cluster runs the jobs concurrently, then collects them.
// A study hands a runner a batch of independent jobs whenever it can (every group of a bound
// search step, the whole grid of a sweep), which is where a cluster pays off.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "core/status.h"
#include "proto/convert.h"

namespace tolgrasp::analysis {

namespace v1 = ::tolgrasp::v1;

// Called after each finished job of a batch with (jobs finished, jobs in the batch).
using BatchProgress = std::function<void(std::size_t done, std::size_t total)>;

class JobRunner {
 public:
  virtual ~JobRunner() = default;

  // Runs every job and returns their results in the same order. Each result is what
  // `tolgrasp plan` (or `submit --mode sync`) gives for that job: the same candidates, counts,
  // Q, g* and evaluations, bit for bit; only the timing fields, `collection`, `threads` and
  // `workers` depend on the runner. Errors: the first job's error that stops the batch
  // (INVALID_ARGUMENT naming the field for a job that does not resolve, FAILED_PRECONDITION
  // "cancelled", INTERNAL / UNAVAILABLE text for a runner failure); no partial results.
  virtual Result<std::vector<v1::PlanResult>> Run(const std::vector<v1::JobSpec>& jobs,
                                                  const BatchProgress& progress) = 0;

  // "local" or "coordinator HOST:PORT": recorded in study results.
  virtual std::string name() const = 0;
};

class LocalJobRunner final : public JobRunner {
 public:
  // threads >= 1; `cancel`, if given, is polled between perturbations.
  explicit LocalJobRunner(int threads, const std::atomic<bool>* cancel = nullptr);

  Result<std::vector<v1::PlanResult>> Run(const std::vector<v1::JobSpec>& jobs,
                                          const BatchProgress& progress) override;
  std::string name() const override { return "local"; }

 private:
  int threads_;
  const std::atomic<bool>* cancel_;
};

// Plans one job in-process exactly as `tolgrasp plan` does (ResolveJob, PlanLocal,
// MakePlanResult with collection "local").
Result<v1::PlanResult> PlanJobLocally(const v1::JobSpec& job, int threads,
                                      const std::atomic<bool>* cancel = nullptr);

// Runs one job through `runner` and returns its result.
Result<v1::PlanResult> RunOne(JobRunner& runner, const v1::JobSpec& job);

}  // namespace tolgrasp::analysis
