#include "analysis/job_runner.h"

#include <utility>

#include "core/planner.h"

namespace tolgrasp::analysis {

Result<v1::PlanResult> PlanJobLocally(const v1::JobSpec& job, int threads,
                                      const std::atomic<bool>* cancel) {
  Result<ResolvedJob> resolved = ResolveJob(job);
  if (!resolved.ok()) return resolved.status();
  LocalPlanOptions options;
  options.threads = threads;
  options.cancel = cancel;
  Result<LocalPlanOutput> planned = PlanLocal(resolved->model, resolved->schedule, options);
  if (!planned.ok()) return planned.status();
  v1::PlanResult result =
      MakePlanResult(*resolved, planned->summary, planned->wall_time_seconds, "local");
  result.set_threads(static_cast<std::uint32_t>(threads));
  result.set_workers(0);
  return result;
}

LocalJobRunner::LocalJobRunner(int threads, const std::atomic<bool>* cancel)
    : threads_(threads < 1 ? 1 : threads), cancel_(cancel) {}

Result<std::vector<v1::PlanResult>> LocalJobRunner::Run(const std::vector<v1::JobSpec>& jobs,
                                                        const BatchProgress& progress) {
  std::vector<v1::PlanResult> results;
  results.reserve(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    Result<v1::PlanResult> result = PlanJobLocally(jobs[i], threads_, cancel_);
    if (!result.ok()) return result.status();
    results.push_back(std::move(result).value());
    if (progress) progress(i + 1, jobs.size());
  }
  return results;
}

Result<v1::PlanResult> RunOne(JobRunner& runner, const v1::JobSpec& job) {
  Result<std::vector<v1::PlanResult>> results = runner.Run({job}, {});
  if (!results.ok()) return results.status();
  return std::move(results->front());
}

}  // namespace tolgrasp::analysis
