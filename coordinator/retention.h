// Retention of finished jobs: a background thread that, every `period`, deletes the jobs that
// ended (DONE, FAILED, CANCELLED) more than `retain` ago, with their shards and results
// (JobStore::DeleteEndedBefore). Queued and running jobs are never touched. retain = 0 keeps
// every job forever.
//
// Thread safety: Start/Stop from one thread; the sweep runs on its own thread and only calls
// the (internally locked) JobStore.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "coordinator/job_store.h"

namespace tolgrasp::coordinator {

// "7d", "12h", "30m", "45s", "90" (seconds), "0" (forever); errors name --retain.
Result<std::chrono::seconds> ParseDuration(const std::string& text, const std::string& flag);

class Retention {
 public:
  Retention(JobStore& store, std::chrono::seconds retain, std::chrono::milliseconds period)
      : store_(store), retain_(retain), period_(period) {}
  ~Retention() { Stop(); }
  Retention(const Retention&) = delete;
  Retention& operator=(const Retention&) = delete;

  void Start();  // a first sweep at once, then every period (nothing if retain is 0)
  void Stop();
  // One sweep now; returns how many jobs were deleted.
  std::size_t SweepOnce();

 private:
  JobStore& store_;
  const std::chrono::seconds retain_;
  const std::chrono::milliseconds period_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;  // guarded by mu_
  std::thread thread_;
};

}  // namespace tolgrasp::coordinator
