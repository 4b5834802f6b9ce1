// The coordinator's view of its workers: one gRPC channel per worker address, a periodic
// grpc.health.v1 probe (with a deadline) per worker, the worker's Info (version, threads) and
// the per-worker in-flight limit derived from it. Addresses come from a static list and/or
// dns:///name:port targets, which are re-resolved periodically (getaddrinfo; every address is
// one worker) so pods behind a Kubernetes headless service join and leave, and/or file:PATH
// targets (a file of host:port lines, or a directory of such files, one per worker), re-read
// as often, so workers that register themselves (a Slurm job array's tasks) join and leave.
//
// A worker is dispatchable when its last probe (or last call) succeeded. A call that fails
// with UNAVAILABLE (connection lost, or the worker draining: proto/drain.h) marks it
// unhealthy at once; the next probe answering SERVING brings it back.
//
// Thread safety: all methods may be called from any thread (one internal mutex). The
// on_change callback is invoked without the mutex held.
#pragma once

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/status.h"
#include "proto/tolgrasp.grpc.pb.h"

namespace tolgrasp::coordinator {

namespace v1 = ::tolgrasp::v1;

struct WorkerPoolOptions {
  std::vector<std::string> targets;  // "host:port", "dns:///name:port" or "file:PATH"
  std::chrono::milliseconds health_interval{1000};
  std::chrono::milliseconds health_timeout{1000};
  std::chrono::milliseconds resolve_interval{5000};
  int max_message_bytes = 64 * 1024 * 1024;
  std::uint32_t slots_override = 0;  // > 0: in-flight limit per worker instead of its threads
  // Mutual TLS to the workers (proto/tls.h); nullptr: plaintext.
  std::shared_ptr<grpc::ChannelCredentials> credentials;
};

// Parses "--workers a:1,b:2,dns:///svc:50051,file:/run/workers"; errors name "--workers" and
// the bad item.
Result<std::vector<std::string>> ParseWorkerTargets(const std::string& list);

class WorkerPool {
 public:
  struct Worker {
    std::string address;
    std::shared_ptr<grpc::Channel> channel;
    std::unique_ptr<v1::Worker::Stub> stub;
    std::unique_ptr<grpc::GenericStub> generic;  // for grpc.health.v1.Health/Check
    // Guarded by the pool's mutex:
    bool healthy = false;
    bool info_known = false;
    bool gone = false;  // no longer in DNS; dropped once idle
    // Answered with impossible counts (a broken or hostile worker): never used again.
    bool quarantined = false;
    std::uint32_t cores = 0, threads = 0, limit = 0, in_flight = 0;
    std::uint64_t done = 0, failed = 0;
    std::string version;
    // Shards it takes in one EvaluateShards call (InfoResponse.max_batch_shards; 0: unknown
    // or an earlier version, which gets one shard per call). Read without the pool's mutex.
    std::atomic<std::uint32_t> max_batch_shards{0};
    // The largest message it sends (InfoResponse.max_message_bytes; 0: unknown, the
    // coordinator's own limit applies). Read without the pool's mutex.
    std::atomic<std::uint64_t> max_message_bytes{0};
    // Bumped each time a probe reports max_batch_shards > 1 after one that did not (or after
    // the worker was unreachable): a worker that may have been upgraded in place, whose earlier
    // "no EvaluateShards" no longer holds. Read without the pool's mutex.
    std::atomic<std::uint32_t> batch_epoch{0};
    // It keeps no resolved job (InfoResponse.job_cache_disabled): every shard sent to it
    // carries the spec. Read without the pool's mutex.
    std::atomic<bool> caches_no_job{false};
  };
  // kImplausible: the call succeeded but its counts were impossible (quarantines the worker).
  // kJobUnknown: the worker lacked the job the shard named (sent again with its spec; not a
  // failure).
  enum class Outcome {
    kOk,
    kFailed,
    kUnavailable,
    kDraining,
    kCancelled,
    kImplausible,
    kJobUnknown
  };
  // Which workers Acquire may return when `avoid` (where the shard already failed) is given.
  enum class Avoid {
    kPrefer,      // any, preferring those not avoided
    kStrict,      // never an avoided one
    kUnlessOnly,  // an avoided one only if no other healthy worker exists at all (busy or not)
  };

  WorkerPool(WorkerPoolOptions options, std::function<void()> on_change);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Resolves and probes once (synchronously), then keeps doing so in the background.
  void Start();
  // A worker that has no channel and is never probed: healthy at once with `threads` threads
  // (in-flight limit: slots_override or `threads`). For a simulated cluster, whose transport
  // (coordinator/shard_transport.h) does not use the stub; not for a pool that was Start()ed.
  void AddStatic(const std::string& address, std::uint32_t threads);
  void Stop();

  // A slot is one call in flight, of one shard or of several (EvaluateShards): a call of
  // several small shards costs the worker what one shard of their total size would.
  // A healthy worker with a free slot, counted in flight; prefers workers not in `avoid` and
  // the most lightly loaded. `strict`: never return one in `avoid`. nullptr if none.
  std::shared_ptr<Worker> Acquire(const std::vector<std::string>& avoid, bool strict) {
    return Acquire(avoid, strict ? Avoid::kStrict : Avoid::kPrefer);
  }
  std::shared_ptr<Worker> Acquire(const std::vector<std::string>& avoid, Avoid policy);
  void Release(const std::shared_ptr<Worker>& worker, Outcome outcome);
  // One shard's outcome on `worker` (counts, health, quarantine), and the call's slot given back
  // if `release_slot`: a call of several shards (EvaluateShards) records each of its shards and
  // gives its one slot back with the last.
  void Record(const std::shared_ptr<Worker>& worker, Outcome outcome, bool release_slot);

  std::uint32_t TotalSlots() const;  // sum of limits over healthy workers
  std::uint32_t HealthyCount() const;
  std::uint32_t FreeSlots() const;
  std::vector<v1::WorkerStatus> Status() const;
  // Threads of the named workers (for PlanResult.threads).
  std::uint32_t ThreadsOf(const std::vector<std::string>& addresses) const;

 private:
  void Run();
  void Resolve();
  void ProbeAll();
  std::shared_ptr<Worker> MakeWorker(const std::string& address) const;

  const WorkerPoolOptions options_;
  const std::function<void()> on_change_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::shared_ptr<Worker>> workers_;  // guarded by mu_
  // What each file: target named at its last successful read (Resolve's thread only).
  std::map<std::string, std::vector<std::string>> file_targets_;
  bool stop_ = false;                             // guarded by mu_
  std::thread thread_;
};

}  // namespace tolgrasp::coordinator
