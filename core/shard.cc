#include "core/shard.h"

#include <algorithm>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/grasp_evaluator.h"
#include "core/perturbation.h"

namespace tolgrasp {
namespace {

// Perturbations a thread claims at a time from the shared counter: small enough to balance
// uneven perturbations (rejected ones are nearly free), large enough that the counter and the
// progress lock are touched rarely. Counts are integers, so the split never changes a result.
constexpr std::uint64_t kBlockSize = 4;

}  // namespace

void ShardCounts::Add(const ShardCounts& other) {
  // A default-constructed ShardCounts is the identity: it adopts the other's active list.
  if (successes.empty() && evaluated == 0) successes.assign(other.successes.size(), 0);
  if (successes.size() != other.successes.size()) {
    throw std::invalid_argument("ShardCounts::Add: " + std::to_string(other.successes.size()) +
                                " counts added to " + std::to_string(successes.size()));
  }
  for (std::size_t i = 0; i < successes.size(); ++i) {
    successes[i] += other.successes[i];
  }
  evaluated += other.evaluated;
  rejected += other.rejected;
}

std::vector<bool> BoundaryCandidates(const JobModel& job) {
  std::vector<bool> boundary(job.candidates.size(), false);
  if (!job.tolerance.IsZero()) return boundary;
  const PerturbationSampler sampler(job.part, job.tolerance, job.seed);
  PerturbedPart part;
  if (sampler.Sample(0, &part) != PerturbationStatus::kValid) return boundary;
  for (std::size_t i = 0; i < job.candidates.size(); ++i) {
    boundary[i] = OnBoundary(part, job.candidates[i], job.gripper);
  }
  return boundary;
}

Result<ShardCounts> EvaluateShard(const JobModel& job, IndexRange range,
                                  std::span<const std::uint32_t> active, int threads,
                                  const std::atomic<bool>* cancel,
                                  const std::function<void(std::uint64_t)>& progress) {
  if (range.begin > range.end) {
    return Status::InvalidArgument("range: begin " + std::to_string(range.begin) +
                                   " is after end " + std::to_string(range.end));
  }
  if (threads < 1) {
    return Status::InvalidArgument("threads: must be >= 1, got " + std::to_string(threads));
  }
  for (std::size_t i = 0; i < active.size(); ++i) {
    if (active[i] >= job.candidates.size()) {
      return Status::InvalidArgument("active[" + std::to_string(i) + "]: candidate " +
                                     std::to_string(active[i]) + " out of range, the job has " +
                                     std::to_string(job.candidates.size()));
    }
  }
  if (Status s = ValidateTolerance(job.tolerance, job.part.outline.size()); !s.ok()) return s;
  if (Status s = ValidateGripper(job.gripper); !s.ok()) return s;

  const PerturbationSampler sampler(job.part, job.tolerance, job.seed);
  // Resolve the active grasps once; every thread reads them.
  std::vector<Grasp> grasps;
  grasps.reserve(active.size());
  for (std::uint32_t i : active) grasps.push_back(job.candidates[i]);
  // Zero tolerance: boundary grasps never count as successes (every sample is the nominal part).
  std::vector<bool> boundary(grasps.size(), false);
  if (job.tolerance.IsZero() && range.size() > 0) {
    PerturbedPart nominal;
    if (sampler.Sample(0, &nominal) == PerturbationStatus::kValid) {
      for (std::size_t g = 0; g < grasps.size(); ++g) {
        boundary[g] = OnBoundary(nominal, grasps[g], job.gripper);
      }
    }
  }

  const std::uint64_t total = range.size();
  const std::uint64_t blocks = (total + kBlockSize - 1) / kBlockSize;
  const unsigned thread_count = static_cast<unsigned>(
      std::min<std::uint64_t>(static_cast<std::uint64_t>(threads), std::max<std::uint64_t>(blocks, 1)));

  std::atomic<std::uint64_t> next_block{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;  // guards done, failure, progress calls
  std::uint64_t done = 0;
  Status failure;
  std::vector<ShardCounts> partial(thread_count);

  auto cancelled = [&] {
    return stop.load(std::memory_order_relaxed) ||
           (cancel != nullptr && cancel->load(std::memory_order_relaxed));
  };
  auto work = [&](unsigned t) {
    ShardCounts& counts = partial[t];
    counts.successes.assign(grasps.size(), 0);
    try {
      GraspEvaluator evaluator(job.gripper);
      PerturbedPart part;
      while (!cancelled()) {
        const std::uint64_t block = next_block.fetch_add(1, std::memory_order_relaxed);
        if (block >= blocks) break;
        const std::uint64_t first = range.begin + block * kBlockSize;
        const std::uint64_t last = std::min(first + kBlockSize, range.end);
        std::uint64_t finished = 0;
        for (std::uint64_t k = first; k < last; ++k) {
          if (cancelled()) break;
          ++counts.evaluated;
          ++finished;
          // Invalid samples are failures for every grasp (docs/model.md): not resampled.
          if (sampler.Sample(k, &part) != PerturbationStatus::kValid) {
            ++counts.rejected;
            continue;
          }
          evaluator.Reset(part);
          for (std::size_t g = 0; g < grasps.size(); ++g) {
            if (!boundary[g] && evaluator.Succeeds(grasps[g])) ++counts.successes[g];
          }
        }
        if (progress) {
          std::lock_guard<std::mutex> lock(mutex);
          done += finished;
          progress(done);
        }
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if (failure.ok()) failure = Status::Internal(std::string("evaluating shard: ") + e.what());
      stop = true;
    }
  };

  if (thread_count <= 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(thread_count);
    for (unsigned t = 0; t < thread_count; ++t) pool.emplace_back(work, t);
    for (std::thread& thread : pool) thread.join();
  }
  if (!failure.ok()) return failure;

  ShardCounts result;
  result.successes.assign(grasps.size(), 0);
  for (const ShardCounts& counts : partial) {
    for (std::size_t g = 0; g < grasps.size(); ++g) result.successes[g] += counts.successes[g];
    result.evaluated += counts.evaluated;
    result.rejected += counts.rejected;
  }
  // Only a cancellation can leave perturbations unevaluated; partial counts are not returned.
  if (result.evaluated < total) return Status::FailedPrecondition("cancelled");
  return result;
}

}  // namespace tolgrasp
