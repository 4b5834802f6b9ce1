#include "core/planner.h"

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace tolgrasp {
namespace {

PlanProgress ProgressOf(const AdaptivePlan& plan, const WorkUnit& unit, std::uint64_t done) {
  if (unit.confirmation) {
    return PlanProgress{unit.round, done, unit.range.size(), unit.active.size(), plan.q_star(),
                        true};
  }
  return PlanProgress{unit.round, plan.perturbations_done() + done, plan.perturbations_total(),
                      plan.active_count(), plan.q_star(), false};
}

// Evaluates one unit. With a progress callback the evaluation runs on a helper thread while
// the caller's thread relays EvaluateShard's progress (which arrives on worker threads), so
// the callback always runs on the caller's thread, as planner.h promises.
Result<ShardCounts> EvaluateUnit(const JobModel& job, const WorkUnit& unit,
                                 const LocalPlanOptions& options, const AdaptivePlan& plan) {
  if (!options.progress) {
    return EvaluateShard(job, unit.range, unit.active, options.threads, options.cancel);
  }
  std::mutex mutex;
  std::condition_variable changed;
  bool finished = false, updated = false;
  std::uint64_t latest = 0;
  std::optional<Result<ShardCounts>> result;
  std::thread runner([&] {
    Result<ShardCounts> r = EvaluateShard(
        job, unit.range, unit.active, options.threads, options.cancel, [&](std::uint64_t done) {
          std::lock_guard<std::mutex> lock(mutex);
          latest = done;
          updated = true;
          changed.notify_one();
        });
    std::lock_guard<std::mutex> lock(mutex);
    result.emplace(std::move(r));
    finished = true;
    changed.notify_one();
  });
  // A throwing callback must not unwind past the joinable runner: stop relaying, let the unit
  // finish, then rethrow.
  std::exception_ptr callback_error;
  std::unique_lock<std::mutex> lock(mutex);
  while (!finished) {
    changed.wait(lock, [&] { return finished || updated; });
    if (updated && !finished && !callback_error) {
      updated = false;
      const std::uint64_t done = latest;
      lock.unlock();
      try {
        options.progress(ProgressOf(plan, unit, done));
      } catch (...) {
        callback_error = std::current_exception();
      }
      lock.lock();
    }
    updated = false;
  }
  lock.unlock();
  runner.join();
  if (callback_error) std::rethrow_exception(callback_error);
  return std::move(*result);
}

}  // namespace

Result<LocalPlanOutput> PlanLocal(const JobModel& job, const ScheduleOptions& schedule,
                                  const LocalPlanOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (Status s = ValidateSchedule(schedule); !s.ok()) return s;
  if (job.candidates.empty()) {
    return Status::InvalidArgument("candidates: the job has no candidate grasps");
  }
  if (options.threads < 1) {
    return Status::InvalidArgument("threads: must be >= 1, got " +
                                   std::to_string(options.threads));
  }
  AdaptivePlan plan(job.candidates.size(), schedule);
  auto report = [&](std::uint32_t round) {
    if (!options.progress) return;
    options.progress(PlanProgress{round, plan.perturbations_done(), plan.perturbations_total(),
                                  plan.active_count(), plan.q_star()});
  };
  report(0);
  while (!plan.done()) {
    const WorkUnit unit = plan.Next();
    Result<ShardCounts> counts = EvaluateUnit(job, unit, options, plan);
    if (!counts.ok()) return counts.status();
    const std::uint64_t evaluated = counts->evaluated;
    plan.Complete(*counts);
    if (unit.confirmation) {
      if (options.progress) options.progress(ProgressOf(plan, unit, evaluated));
    } else {
      report(unit.round);
    }
  }
  LocalPlanOutput output;
  output.summary = plan.Summarize();
  output.wall_time_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return output;
}

}  // namespace tolgrasp
