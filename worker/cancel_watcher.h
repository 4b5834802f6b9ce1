// Turns gRPC's "the client went away" into core's cancel flag. core's EvaluateShard polls an
// std::atomic<bool> between perturbations; the synchronous gRPC API only offers
// ServerContext::IsCancelled(), which nobody would otherwise look at while the handler thread
// computes. One watcher thread polls every registered call and raises its flag.
//
// Thread safety: all methods may be called from any thread.
#pragma once

#include <grpcpp/server_context.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <thread>

namespace tolgrasp::worker {

class CancelWatcher {
 public:
  // `period`: how often IsCancelled() is polled; a cancelled shard stops within about this
  // plus one perturbation's evaluation time.
  explicit CancelWatcher(std::chrono::milliseconds period);
  ~CancelWatcher();
  CancelWatcher(const CancelWatcher&) = delete;
  CancelWatcher& operator=(const CancelWatcher&) = delete;

  // While registered, `*flag` is set once `context` is cancelled (or on Shutdown()).
  // REQUIRES: both outlive the registration.
  std::uint64_t Register(grpc::ServerContext* context, std::atomic<bool>* flag);
  void Unregister(std::uint64_t id);
  // Raises every registered flag and every later one: used for graceful shutdown.
  void CancelAll();

 private:
  void Run();

  struct Entry {
    grpc::ServerContext* context;
    std::atomic<bool>* flag;
  };
  const std::chrono::milliseconds period_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::uint64_t, Entry> entries_;  // guarded by mu_
  std::uint64_t next_id_ = 1;               // guarded by mu_
  bool stop_ = false;                       // guarded by mu_
  bool cancel_all_ = false;                 // guarded by mu_
  std::thread thread_;
};

}  // namespace tolgrasp::worker
