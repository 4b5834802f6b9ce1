// The Worker gRPC service: evaluates one shard (a perturbation index range of a job on a set
// of active candidates) with core's EvaluateShard and returns integer counts; EvaluateShards
// does the same for several shards of one job in one call, spread over the worker's threads,
// with a status per shard (docs/operations.md "Several shards per call"). Stateless in
// meaning: a request carries the whole job or names it by its SHA-256 (ShardRequest.job_hash);
// the only memory between calls is the resolved-job cache (worker/job_cache.h), from which a
// named job is served or answered FAILED_PRECONDITION "job unknown: <hex>", and the counters
// reported by Info.
//
// Thread safety: the synchronous gRPC server calls the handlers from its own thread pool;
// counters are atomics, the cache and the cancel watcher lock internally.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <cstdint>
#include <string>

#include "proto/convert.h"
#include "proto/tolgrasp.grpc.pb.h"
#include "worker/cancel_watcher.h"
#include "worker/job_cache.h"

namespace tolgrasp::worker {

struct WorkerOptions {
  int threads = 1;                // evaluation threads shared by all concurrent shards
  std::string name;               // reported in ShardResponse.worker (address or hostname)
  JobLimits limits;               // the same limits the coordinator enforces
  std::size_t cache_bytes = std::size_t{256} << 20;  // resolved jobs kept (LRU by bytes)
  std::uint32_t max_batch_shards = 1024;  // shards accepted in one EvaluateShards call
  // The server's send limit (--max-message-mb): a batch whose answer could exceed it is
  // refused up front (RESOURCE_EXHAUSTED), before any compute.
  std::size_t max_message_bytes = std::size_t{64} << 20;
};

class WorkerService final : public v1::Worker::Service {
 public:
  explicit WorkerService(WorkerOptions options);

  grpc::Status EvaluateShard(grpc::ServerContext* context, const v1::ShardRequest* request,
                             v1::ShardResponse* response) override;
  // The batch's job is found once (by name or from its spec, as for EvaluateShard) and its
  // active list checked once; its shards then run on up to the call's share of the worker's
  // threads, one shard per thread at a time. A shard's own error (a bad range) is its
  // ShardResult; a drain stops the shards not yet done (each answered "worker draining") and
  // returns the others; a cancelled call is CANCELLED as a whole.
  grpc::Status EvaluateShards(grpc::ServerContext* context, const v1::ShardBatchRequest* request,
                              v1::ShardBatchResponse* response) override;
  grpc::Status Info(grpc::ServerContext* context, const v1::InfoRequest* request,
                    v1::InfoResponse* response) override;

  // Makes every running and later shard stop (graceful shutdown).
  void CancelAll() { watcher_.CancelAll(); }
  // Graceful drain (SIGTERM): from now on every new shard, and every running shard once it has
  // stopped, is answered UNAVAILABLE "worker draining: ..." (proto/drain.h), so the
  // coordinator requeues it elsewhere without counting an attempt. Call after the health
  // status went NOT_SERVING.
  void Drain() {
    draining_ = true;
    watcher_.CancelAll();
  }

 private:
  using Candidates = google::protobuf::RepeatedPtrField<v1::GraspPose>;
  // Validates and resolves a job (and candidate list, if any): a cache miss.
  Result<std::shared_ptr<const CachedJob>> Resolve(const v1::JobSpec& spec,
                                                   const Candidates& candidates);
  // A call's job: from the cache by `job_hash`, or resolved from `spec` (nullptr: not sent;
  // checked against the name it claims). Errors are the RPC's answer.
  grpc::Status FindJob(const std::string& job_hash, const v1::JobSpec* spec,
                       const Candidates& candidates, std::shared_ptr<const CachedJob>* job);
  // The call's threads: its share of the worker's (`requested` > 0: that many, at most all).
  int ThreadsForCall(std::uint32_t requested) const;

  const WorkerOptions options_;
  JobCache cache_;
  CancelWatcher watcher_;
  std::atomic<std::uint64_t> served_{0};     // shards answered with OK
  std::atomic<std::uint64_t> batches_{0};    // EvaluateShards calls answered with OK
  std::atomic<std::uint64_t> cancelled_{0};  // shards stopped because the call was cancelled
  std::atomic<std::uint64_t> in_flight_{0};
  std::atomic<bool> draining_{false};
};

}  // namespace tolgrasp::worker
