// The Worker gRPC service: evaluates one shard (a perturbation index range of a job on a set
// of active candidates) with core's EvaluateShard and returns integer counts. Stateless: every
// request carries the whole job; the only memory between calls is the resolved-job cache
// (worker/job_cache.h) and the counters reported by Info.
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
  std::size_t cache_entries = 4;  // resolved jobs kept (LRU)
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
  Result<std::shared_ptr<const CachedJob>> Resolve(const v1::ShardRequest& request);

  const WorkerOptions options_;
  JobCache cache_;
  CancelWatcher watcher_;
  std::atomic<std::uint64_t> served_{0};     // shards answered with OK
  std::atomic<std::uint64_t> cancelled_{0};  // shards stopped because the call was cancelled
  std::atomic<std::uint64_t> in_flight_{0};
  std::atomic<bool> draining_{false};
};

}  // namespace tolgrasp::worker
