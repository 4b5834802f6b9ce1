// The Coordinator gRPC service: validates and accepts jobs (Submit), streams their progress
// (Watch), serves results from the store (Result), cancels (Cancel) and lists jobs and
// workers. Validation errors are INVALID_ARGUMENT naming the field ("job.part.vertices[3]",
// "shards", "first", ...); limits are RESOURCE_EXHAUSTED naming the limit.
//
// Thread safety: handlers run on the gRPC server's threads; all shared state lives in the
// Scheduler, JobStore and WorkerPool, which lock internally.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <cstdint>

#include "coordinator/auth.h"
#include "coordinator/job_store.h"
#include "coordinator/scheduler.h"
#include "coordinator/worker_pool.h"
#include "proto/tolgrasp.grpc.pb.h"

namespace tolgrasp::coordinator {

struct ServiceOptions {
  JobLimits limits;
  std::size_t max_jobs = 1000;                      // unfinished jobs accepted at once
  std::uint32_t max_shards = 100'000;               // n of first-k / explicit sync shard count
  std::chrono::milliseconds watch_min_period{100};  // at most ~10 progress events a second
  std::chrono::milliseconds watch_heartbeat{1000};  // an event at least this often
  Authenticator auth;                               // --tokens (default: off)
};

class CoordinatorService final : public v1::Coordinator::Service {
 public:
  CoordinatorService(Scheduler& scheduler, JobStore& store, WorkerPool& pool,
                     ServiceOptions options);

  grpc::Status Submit(grpc::ServerContext* context, const v1::SubmitRequest* request,
                      v1::SubmitResponse* response) override;
  grpc::Status Watch(grpc::ServerContext* context, const v1::JobRef* request,
                     grpc::ServerWriter<v1::ProgressEvent>* writer) override;
  grpc::Status Result(grpc::ServerContext* context, const v1::JobRef* request,
                      v1::ResultResponse* response) override;
  grpc::Status Cancel(grpc::ServerContext* context, const v1::JobRef* request,
                      v1::CancelResponse* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                        v1::ListJobsResponse* response) override;
  grpc::Status ListWorkers(grpc::ServerContext* context, const v1::ListWorkersRequest* request,
                           v1::ListWorkersResponse* response) override;
  grpc::Status Delete(grpc::ServerContext* context, const v1::JobRef* request,
                      v1::DeleteResponse* response) override;

  // Ends every Watch stream (graceful shutdown).
  void Shutdown() { shutting_down_ = true; }

 private:
  // Checks mode, shards, first and shard_size against the resolved schedule.
  grpc::Status ValidateCollection(const v1::SubmitRequest& request, const ResolvedJob& job) const;

  // Authenticates the call and checks that the caller may access job `id`: OK, or
  // UNAUTHENTICATED, NOT_FOUND, PERMISSION_DENIED.
  grpc::Status Authorize(const grpc::ServerContext& context, const std::string& id) const;

  Scheduler& scheduler_;
  JobStore& store_;
  WorkerPool& pool_;
  const ServiceOptions options_;
  std::atomic<bool> shutting_down_{false};
};

}  // namespace tolgrasp::coordinator
