#include "coordinator/admission.h"

#include <algorithm>
#include <string>

namespace tolgrasp::coordinator {
namespace {

std::uint64_t CeilDiv(std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; }

grpc::Status Exhausted(std::string message) {
  return {grpc::StatusCode::RESOURCE_EXHAUSTED, std::move(message)};
}

}  // namespace

std::uint64_t RequestedShards(const v1::SubmitRequest& request, std::uint64_t unit_size) {
  if (unit_size == 0) return 0;
  if (request.mode() == v1::COLLECTION_MODE_FIRST_K) return request.shards();
  if (request.shard_size() > 0) return CeilDiv(unit_size, request.shard_size());
  if (request.shards() > 0) return std::min<std::uint64_t>(request.shards(), unit_size);
  return 0;
}

grpc::Status CheckShardCounts(const v1::SubmitRequest& request, const ScheduleOptions& schedule,
                              const AdmissionLimits& limits) {
  const bool blocks = schedule.convergence.enabled || schedule.trace;
  const std::uint64_t every = std::max<std::uint64_t>(1, schedule.convergence.check_every);
  std::uint64_t total = 0;
  const auto unit = [&](std::uint64_t begin, std::uint64_t end, const std::string& what) {
    const std::uint64_t shards = RequestedShards(request, end - begin);
    if (shards > limits.max_shards) {
      const std::string cut = request.shard_size() > 0
                                  ? "shard_size " + std::to_string(request.shard_size())
                                  : "shards " + std::to_string(request.shards());
      return Exhausted(cut + " cuts " + what + " of " + std::to_string(end - begin) +
                       " perturbations into " + std::to_string(shards) +
                       " shards, over the limit max_shards = " + std::to_string(limits.max_shards) +
                       " per round (coordinator --max-shards)");
    }
    total += shards;
    if (total > limits.max_job_shards) {
      return Exhausted("the job would be cut into more than " +
                       std::to_string(limits.max_job_shards) +
                       " shards in all, over the limit max_job_shards (coordinator "
                       "--max-job-shards); use a larger shard_size or fewer shards");
    }
    return grpc::Status::OK;
  };
  // The units AdaptivePlan::Next walks: each round, cut at global multiples of check_every
  // when the plan is blocked, then the confirmation unit. The walk stops at the first excess,
  // so its length is bounded by max_job_shards as well as by the number of units.
  std::uint64_t index = 0;
  for (std::size_t m = 0; m < schedule.perturbations_per_round.size(); ++m) {
    const std::uint64_t round_end = index + schedule.perturbations_per_round[m];
    const std::string what = "round " + std::to_string(m + 1);
    while (index < round_end) {
      const std::uint64_t end =
          blocks ? std::min(round_end, (index / every + 1) * every) : round_end;
      if (grpc::Status s = unit(index, end, what); !s.ok()) return s;
      index = end;
    }
  }
  const std::uint64_t end = PerturbationIndexEnd(schedule);
  if (end > index) return unit(index, end, "the confirmation unit");
  return grpc::Status::OK;
}

std::uint64_t ShardRequestBytesBound(const v1::SubmitRequest& request, std::size_t candidates) {
  // job_id (a tag, a length, the id: 64 bytes covers any id this coordinator makes), shard id
  // (tag + varint), range (tag, length, two tagged varints), threads, and the job with its tag
  // and length; the active list packed: tag, length, one varint <= 5 bytes per candidate.
  constexpr std::uint64_t kFixed = 64 + 11 + 24 + 6 + 11 + 11;
  return kFixed + request.job().ByteSizeLong() + 5ull * candidates;
}

grpc::Status CheckMessageSize(const v1::SubmitRequest& request, std::size_t candidates,
                              const AdmissionLimits& limits) {
  const std::uint64_t bytes = ShardRequestBytesBound(request, candidates);
  if (bytes <= limits.max_message_bytes) return grpc::Status::OK;
  return Exhausted("job: " + std::to_string(request.job().ByteSizeLong()) +
                   " bytes serialized; with its " + std::to_string(candidates) +
                   " candidates each shard request could be " + std::to_string(bytes) +
                   " bytes, over the limit of " + std::to_string(limits.max_message_bytes) +
                   " bytes per message (coordinator --max-message-mb " +
                   std::to_string(limits.max_message_bytes / (1024 * 1024)) +
                   "); make the part or candidate list smaller");
}

grpc::Status CheckCollection(const v1::SubmitRequest& request, const ScheduleOptions& schedule,
                             std::uint64_t max_shards) {
  const auto invalid = [](std::string message) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, std::move(message));
  };
  if (request.shards() > max_shards) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "shards: " + std::to_string(request.shards()) +
                " exceeds the limit max_shards = " + std::to_string(max_shards)};
  }
  switch (request.mode()) {
    case v1::COLLECTION_MODE_UNSPECIFIED:
    case v1::COLLECTION_MODE_SYNC:
      if (request.first() != 0) {
        return invalid("first: only meaningful with mode first-k, got " +
                       std::to_string(request.first()));
      }
      return grpc::Status::OK;
    case v1::COLLECTION_MODE_FIRST_K:
      break;
    default:
      return invalid("mode: unknown collection mode " + std::to_string(request.mode()));
  }
  const std::uint32_t n = request.shards(), k = request.first();
  if (n == 0) return invalid("shards: first-k needs the number of shards n >= 1, got 0");
  if (k == 0 || k > n) {
    return invalid("first: must be in [1, shards = " + std::to_string(n) + "], got " +
                   std::to_string(k));
  }
  if (request.shard_size() != 0) {
    return invalid("shard_size: first-k cuts each round into `shards` shards; got shard_size " +
                   std::to_string(request.shard_size()));
  }
  const auto& rounds = schedule.perturbations_per_round;
  for (std::size_t m = 0; m < rounds.size(); ++m) {
    if (rounds[m] < n) {
      return invalid("shards: " + std::to_string(n) + " shards do not fit round " +
                     std::to_string(m) + " of " + std::to_string(rounds[m]) +
                     " perturbations (perturbations_per_round[" + std::to_string(m) + "])");
    }
  }
  // Trace cuts the same blocks as convergence.
  if ((schedule.convergence.enabled || schedule.trace) && schedule.convergence.check_every < n) {
    return invalid("shards: " + std::to_string(n) +
                   " shards do not fit a convergence block of convergence.check_every = " +
                   std::to_string(schedule.convergence.check_every) + " perturbations");
  }
  std::uint64_t total = 0;
  for (std::uint64_t m : rounds) total += m;
  const std::uint64_t confirmation = PerturbationIndexEnd(schedule) - total;  // 0 or C
  if (confirmation > 0 && confirmation < n) {
    return invalid("shards: " + std::to_string(n) +
                   " shards do not fit the confirmation unit of confirmation.perturbations = " +
                   std::to_string(confirmation) + " perturbations");
  }
  return grpc::Status::OK;
}

}  // namespace tolgrasp::coordinator
