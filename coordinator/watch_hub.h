// Watch streams on gRPC's callback API: every open stream is a WatchHub::Stream (a
// ServerWriteReactor), and ONE hub thread serves them all, so 400 watching clients cost 400
// small objects, not 400 threads blocked in a handler (issue 8, defect 6).
//
// The hub wakes when the scheduler's progress counter changes (Scheduler::WaitForChange) or
// every `tick`, and for each stream that has no write outstanding sends the job's progress
// when it is the first event, when progress changed and `min_period` has passed since the
// stream's last event, or when `heartbeat` has passed. A job that is not active any more gets
// one last event from the store (DONE carries its totals) and the stream finishes.
//
// Threading: only the hub thread calls StartWrite/Finish; the reactions (OnWriteDone,
// OnCancel, OnDone) run on gRPC's threads and only flip flags under mu_ (OnDone frees the
// stream, which can happen only after the hub called Finish). Lock order: mu_ is never held
// while calling the scheduler or the store.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "coordinator/scheduler.h"
#include "proto/tolgrasp.grpc.pb.h"

namespace tolgrasp::coordinator {

class WatchHub {
 public:
  // What to send next for a job: an event (terminal or not) or the status to end with.
  struct Next {
    std::optional<v1::ProgressEvent> event;
    grpc::Status status;  // used when !event
  };
  using Source = std::function<Next(const std::string& job_id)>;

  WatchHub(Scheduler& scheduler, Source source, std::chrono::milliseconds min_period,
           std::chrono::milliseconds heartbeat);
  ~WatchHub();  // finishes every stream still open and joins the hub thread
  WatchHub(const WatchHub&) = delete;
  WatchHub& operator=(const WatchHub&) = delete;

  // A new stream for `job_id` (what the service's callback Watch returns). A non-OK `refusal`
  // (unauthenticated, another owner's job) ends the stream at once with that status.
  grpc::ServerWriteReactor<v1::ProgressEvent>* Open(const std::string& job_id,
                                                    grpc::Status refusal = grpc::Status::OK);
  // Ends every stream (OK) and refuses new ones: graceful shutdown.
  void Shutdown();
  std::size_t open_streams() const;

 private:
  class Stream;
  void Run();
  void Remove(Stream* stream);

  Scheduler& scheduler_;
  const Source source_;
  const std::chrono::milliseconds min_period_, heartbeat_;
  static constexpr std::chrono::milliseconds kTick{50};

  mutable std::mutex mu_;
  std::condition_variable drained_;  // streams_ became empty
  std::set<Stream*> streams_;        // open (not yet OnDone); guarded by mu_
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace tolgrasp::coordinator
