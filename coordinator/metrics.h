// The coordinator's Prometheus metrics (prometheus-cpp), served as text exposition on
// --metrics-listen HOST:PORT at /metrics. Counters and histograms are updated where things
// happen (scheduler, job store); job states and worker health are read at scrape time.
//
//   tolgrasp_jobs{state}                      gauge     jobs in the database by state
//   tolgrasp_shards_dispatched_total          counter   EvaluateShard calls started (backups too)
//   tolgrasp_shards_completed_total           counter   shard results reduced
//   tolgrasp_shards_retried_total             counter   shards queued again after a failure
//   tolgrasp_shards_failed_total              counter   failed attempts (errors, implausible
//   counts) tolgrasp_shards_backed_up_total           counter   backup copies of stragglers
//   tolgrasp_shard_seconds                    histogram wall time of a reduced shard's call
//   tolgrasp_grasp_evaluations_total          counter   candidate x perturbation evaluations
//                                                       reduced (rate() = evaluations/s)
//   tolgrasp_worker_healthy{worker}           gauge     1 if dispatchable
//   tolgrasp_worker_in_flight{worker}         gauge     shards running on it
//   tolgrasp_db_write_seconds                 histogram latency of each database write
//   tolgrasp_db_write_errors_total            counter   database writes that failed
//
// Thread safety: every function may be called from any thread.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "proto/tolgrasp.pb.h"

namespace tolgrasp::coordinator::metrics {

void ShardDispatched(bool backup);
void ShardCompleted(double seconds, std::uint64_t evaluations);
void ShardRetried();
void ShardFailed();
void DbWrite(double seconds, bool ok);

// Read at every scrape.
struct Sources {
  std::function<std::map<v1::JobState, std::uint64_t>()> jobs_by_state;
  std::function<std::vector<v1::WorkerStatus>()> workers;
};

// The HTTP endpoint; serves until destroyed.
class Exposition {
 public:
  // "HOST:PORT" (port 0: any free one). Errors name --metrics-listen.
  static Result<std::unique_ptr<Exposition>> Start(const std::string& listen, Sources sources);
  ~Exposition();
  int port() const { return port_; }

 private:
  struct Impl;
  explicit Exposition(std::unique_ptr<Impl> impl, int port);
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace tolgrasp::coordinator::metrics
