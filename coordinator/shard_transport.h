// How the Scheduler starts and cancels EvaluateShard(s) calls: its seam to a simulated cluster
// (coordinator/sim_cluster.h). The scheduler decides (which shard, which worker, retry,
// backup, first-k); a transport only carries one call: "start this call on this worker with
// this request, deliver (status, response) later" and "cancel this call". The production
// transport is gRPC's callback API on the worker's stub; a simulated one completes calls at
// simulated times.
//
// Contract (what the scheduler relies on, as with gRPC): `done` runs exactly once per Start,
// later (never inside Start or Cancel), on a thread that holds none of the scheduler's locks;
// `context`, `request` and `response` stay alive until then and `response` is filled before it.
// A cancelled call still runs `done` (CANCELLED, or its real status if it had already ended).
// The deadline is the one set on `context` (context->deadline()).
//
// Thread safety: Start/Cancel may be called from any thread.
#pragma once

#include <grpcpp/grpcpp.h>

#include <functional>

#include "coordinator/worker_pool.h"

namespace tolgrasp::coordinator {

class ShardTransport {
 public:
  virtual ~ShardTransport() = default;
  virtual void Start(const WorkerPool::Worker& worker, grpc::ClientContext* context,
                     const v1::ShardRequest* request, v1::ShardResponse* response,
                     std::function<void(grpc::Status)> done) = 0;
  // The same contract for Worker.EvaluateShards: several shards of one job in one call; the
  // response holds one ShardResult per shard when the status is OK.
  virtual void StartBatch(const WorkerPool::Worker& worker, grpc::ClientContext* context,
                          const v1::ShardBatchRequest* request, v1::ShardBatchResponse* response,
                          std::function<void(grpc::Status)> done) = 0;
  // Best effort, like ClientContext::TryCancel: the call may still end with its own status.
  virtual void Cancel(grpc::ClientContext* context) = 0;
};

// Worker.EvaluateShard / EvaluateShards on worker.stub (async callback API); Cancel is TryCancel.
class GrpcShardTransport final : public ShardTransport {
 public:
  void Start(const WorkerPool::Worker& worker, grpc::ClientContext* context,
             const v1::ShardRequest* request, v1::ShardResponse* response,
             std::function<void(grpc::Status)> done) override;
  void StartBatch(const WorkerPool::Worker& worker, grpc::ClientContext* context,
                  const v1::ShardBatchRequest* request, v1::ShardBatchResponse* response,
                  std::function<void(grpc::Status)> done) override;
  void Cancel(grpc::ClientContext* context) override;
};

}  // namespace tolgrasp::coordinator
