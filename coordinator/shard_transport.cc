#include "coordinator/shard_transport.h"

#include <utility>

namespace tolgrasp::coordinator {

void GrpcShardTransport::Start(const WorkerPool::Worker& worker, grpc::ClientContext* context,
                               const v1::ShardRequest* request, v1::ShardResponse* response,
                               std::function<void(grpc::Status)> done) {
  worker.stub->async()->EvaluateShard(context, request, response, std::move(done));
}

void GrpcShardTransport::StartBatch(const WorkerPool::Worker& worker,
                                    grpc::ClientContext* context,
                                    const v1::ShardBatchRequest* request,
                                    v1::ShardBatchResponse* response,
                                    std::function<void(grpc::Status)> done) {
  worker.stub->async()->EvaluateShards(context, request, response, std::move(done));
}

void GrpcShardTransport::Cancel(grpc::ClientContext* context) { context->TryCancel(); }

}  // namespace tolgrasp::coordinator
