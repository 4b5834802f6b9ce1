// The Worker gRPC service: evaluates one shard (a perturbation index range of a job on a set
// of active candidates) with core's EvaluateShard and returns integer counts. Stateless in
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
};

class WorkerService final : public v1::Worker::Service {
 public:
  explicit WorkerService(WorkerOptions options);

  grpc::Status EvaluateShard(grpc::ServerContext* context, const v1::ShardRequest* request,
                             v1::ShardResponse* response) override;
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
  // Validates and resolves the request's job (and candidate list, if any): a cache miss.
  Result<std::shared_ptr<const CachedJob>> Resolve(const v1::ShardRequest& request);
  // The shard's job: from the cache by name, or resolved from the spec it carries (checked
  // against the name it claims). Errors are the RPC's answer.
  grpc::Status FindJob(const v1::ShardRequest& request, std::shared_ptr<const CachedJob>* job);

  const WorkerOptions options_;
  JobCache cache_;
  CancelWatcher watcher_;
  std::atomic<std::uint64_t> served_{0};     // shards answered with OK
  std::atomic<std::uint64_t> cancelled_{0};  // shards stopped because the call was cancelled
  std::atomic<std::uint64_t> in_flight_{0};
  std::atomic<bool> draining_{false};
};

}  // namespace tolgrasp::worker
