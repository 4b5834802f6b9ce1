// The time the Scheduler reads: its seam to a simulated cluster (coordinator/sim_cluster.h).
// Every reading of time in the scheduler goes through a TimeSource: backoff deadlines
// (Task::not_before), shard durations and backup ages (steady time), RPC deadlines and the
// job's started/finished timestamps (system time). The production Scheduler uses
// RealClock(); a simulation passes a clock it advances itself, in one thread, from event to
// event, so a run on virtual time replays exactly for a seed.
//
// Thread safety: Now()/SystemNow() may be called from any thread (the real clock is
// stateless; a simulated clock is only read from its simulation's thread).
#pragma once

#include <chrono>

namespace tolgrasp::coordinator {

class TimeSource {
 public:
  // The scheduler's time points are steady_clock's type on either clock, so its state does not
  // depend on which clock drives it.
  using duration = std::chrono::steady_clock::duration;
  using time_point = std::chrono::steady_clock::time_point;

  virtual ~TimeSource() = default;
  // Monotonic: never decreases between two calls.
  virtual time_point Now() const = 0;
  // Wall time: RPC deadlines (grpc::ClientContext::set_deadline) and the job's timestamps.
  virtual std::chrono::system_clock::time_point SystemNow() const = 0;
};

// steady_clock::now() and system_clock::now(); one shared instance.
TimeSource& RealClock();

}  // namespace tolgrasp::coordinator
