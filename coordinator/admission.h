// Limits checked at Submit, before anything of the job is created (issue 8, defect 3): what a
// job would cost the coordinator is computed from its request and schedule alone, in time
// proportional to its number of work units, never to its perturbations or shards.
//
//   shards per unit   every mode: a sync shard_size (or shard count) and first-k's n alike
//                     may cut no unit (round, convergence block, confirmation) into more than
//                     --max-shards shards; the coordinator's own automatic or --shard-size cut
//                     is clamped to the same bound (Scheduler::CutSync).
//   shards per job    the sum over all units is at most --max-job-shards: it bounds the rows
//                     stored for the job and so the time a restart takes to replay it.
//   message size      every shard request carries the whole job; the largest one this job
//                     can produce must fit --max-message-mb, or every shard would fail later.
#pragma once

#include <grpcpp/support/status.h>

#include <cstdint>

#include "core/adaptive_plan.h"
#include "proto/tolgrasp.pb.h"

namespace tolgrasp::coordinator {

struct AdmissionLimits {
  std::uint64_t max_shards = 100'000;                     // per unit, every mode (--max-shards)
  std::uint64_t max_job_shards = 1'000'000;               // over the whole job (--max-job-shards)
  std::uint64_t max_message_bytes = 64ull * 1024 * 1024;  // (--max-message-mb)
};

// The collection fields (mode, shards, first, shard_size) against the job's schedule, as the
// service checks them at Submit and the simulator (sim_cluster.h) before a run: OK,
// INVALID_ARGUMENT naming the field and value, or RESOURCE_EXHAUSTED for shards > max_shards
// (--max-shards). The one definition, so the simulator refuses exactly what the service does.
grpc::Status CheckCollection(const v1::SubmitRequest& request, const ScheduleOptions& schedule,
                             std::uint64_t max_shards);

// Shards of the unit [begin, end) under the request's sync or first-k cut; 0 when the
// coordinator chooses the cut (sync with neither shard_size nor shards).
std::uint64_t RequestedShards(const v1::SubmitRequest& request, std::uint64_t unit_size);

// OK, or RESOURCE_EXHAUSTED naming the limit, the flag and the numbers.
grpc::Status CheckShardCounts(const v1::SubmitRequest& request, const ScheduleOptions& schedule,
                              const AdmissionLimits& limits);

// An upper bound on the serialized size of any ShardRequest of this job: the job spec, the
// largest active list (every candidate, 5 bytes each at most), ids, range and tags.
std::uint64_t ShardRequestBytesBound(const v1::SubmitRequest& request, std::size_t candidates);
grpc::Status CheckMessageSize(const v1::SubmitRequest& request, std::size_t candidates,
                              const AdmissionLimits& limits);

}  // namespace tolgrasp::coordinator
