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

#include "coordinator/admission.h"
#include "coordinator/auth.h"
#include "coordinator/job_store.h"
#include "coordinator/scheduler.h"
#include "coordinator/watch_hub.h"
#include "coordinator/worker_pool.h"
#include "proto/tolgrasp.grpc.pb.h"

namespace tolgrasp::coordinator {

struct ServiceOptions {
  JobLimits limits;
  std::size_t max_jobs = 1000;                      // unfinished jobs accepted at once
  std::uint32_t max_shards = 100'000;               // n of first-k / explicit sync shard count
  AdmissionLimits admission;  // shards per unit and per job, message size (admission.h)
  std::chrono::milliseconds watch_min_period{100};  // at most ~10 progress events a second
  std::chrono::milliseconds watch_heartbeat{1000};  // an event at least this often
  Authenticator auth;                               // --tokens (default: off)
};

// Watch runs on gRPC's callback API (coordinator/watch_hub.h); the other methods are
// synchronous.
class CoordinatorService final
    : public v1::Coordinator::WithCallbackMethod_Watch<v1::Coordinator::Service> {
 public:
  CoordinatorService(Scheduler& scheduler, JobStore& store, WorkerPool& pool,
                     ServiceOptions options);

  grpc::Status Submit(grpc::ServerContext* context, const v1::SubmitRequest* request,
                      v1::SubmitResponse* response) override;
  grpc::ServerWriteReactor<v1::ProgressEvent>* Watch(grpc::CallbackServerContext* context,
                                                     const v1::JobRef* request) override;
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
  void Shutdown() {
    shutting_down_ = true;
    watch_hub_.Shutdown();
  }
  std::size_t open_watch_streams() const { return watch_hub_.open_streams(); }

 private:
  // What a Watch stream of `job_id` sends next (watch_hub.h).
  WatchHub::Next NextWatchEvent(const std::string& job_id);
  // Checks mode, shards, first and shard_size against the resolved schedule.

  // Authenticates the call and checks that the caller may access job `id`: OK, or
  // UNAUTHENTICATED, NOT_FOUND, PERMISSION_DENIED.
  grpc::Status Authorize(const grpc::ServerContextBase& context, const std::string& id) const;

  Scheduler& scheduler_;
  JobStore& store_;
  WorkerPool& pool_;
  const ServiceOptions options_;
  std::atomic<bool> shutting_down_{false};
  WatchHub watch_hub_;  // last: its thread uses the members above
};

}  // namespace tolgrasp::coordinator
