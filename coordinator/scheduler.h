// Runs accepted jobs on the worker pool. Each job is an AdaptivePlan driven unit by unit (a
// unit is a round, or a convergence block of one); each unit's index range is cut into shards
// that go through one queue, served round-robin over the running jobs so several jobs share
// the workers fairly.
//
// Collection per unit:
//   sync     every shard must come back; the unit's counts are the integer sum over all of
//            them, so the result is bit-identical to the local planner for any worker count
//            and shard size.
//   first-k  n shards are dispatched; the first k to come back are reduced (counts.evaluated
//            is their sum) and the others are cancelled (ClientContext::TryCancel).
// Faults: every call has a deadline; a failed, disconnected or late shard is queued again
// after an exponential backoff with jitter and sent to another worker whenever another
// healthy one exists. What counts towards max_attempts is a failure of the shard itself (an
// error status, malformed counts, a missed deadline); a shard lost with its worker
// (UNAVAILABLE, or cancelled by the worker's side) counts towards max_losses instead, and one
// the worker handed back because it is draining (proto/drain.h) counts nowhere. When a count
// reaches its limit the job FAILS naming the shard and the last error. When a sync unit has nothing
// left to dispatch, a shard running much longer than the unit's typical shard gets a backup copy on
// another idle worker; the first copy back wins and the other is cancelled. Persistence: every
// reduced shard is written to the JobStore before it counts -- before its unit completes, so
// nothing that rests on its counts (the next unit's active set, the result) exists before they
// are stored -- and Restore() can rebuild a job after a crash without evaluating it again.
// Shards are written in groups (group commit): those that came back since the last write go in
// one transaction at the next tick, or at once when a unit completes, so a crash loses at most
// one tick of shards, which are then evaluated again. A failed write is never invisible: a shard
// that cannot be stored FAILS its job (every job with a shard in that transaction) with
// "database write failed: <SQLite's message>", and an end (FAILED,
// CANCELLED, DONE with its result) that cannot be stored is kept in memory -- what
// Progress/UnpersistedResult report -- and written again every second until the database accepts
// it.
//
// Shards name their job (ShardRequest.job_hash): a worker is sent the job's spec with its first
// shard of the job and only the name afterwards; a worker that answers "job unknown" (restarted,
// evicted) gets the shard again with the spec, counted neither as an attempt nor as a loss (at
// most --max-losses times per shard). That resend carries the spec whatever worker it goes to
// (Task::spec_next), so no shard goes name-only twice in a row; a worker that answers "job
// unknown" twice after answering a call that carried the spec (--cache-mb 0, a spec larger than
// its cache, LRU thrashing), and one of an earlier version that answers "job: missing", get the
// spec with every later shard of the job.
// Seams: RPCs go through a ShardTransport and every reading of time through a TimeSource (gRPC and
// the real clocks in production; a simulated cluster on virtual time in
// coordinator/sim_cluster.h), so the same decisions can be replayed on hundreds of nodes.
//
// Thread safety: all public methods may be called from any thread; state is guarded by mu_.
// Add() builds the job and cuts its first unit before taking mu_, so a Submit holds mu_ only
// for O(1) work plus (for a job promoted from the queue later) one unit's cut, at most
// --max-shards tasks.
// Lock order: mu_ before the WorkerPool's and the JobStore's mutexes. RPCs are started and
// cancelled only with mu_ released.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <span>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "coordinator/clock.h"
#include "coordinator/job_store.h"
#include "coordinator/shard_transport.h"
#include "coordinator/worker_pool.h"
#include "core/adaptive_plan.h"
#include "proto/convert.h"

namespace tolgrasp::coordinator {

struct SchedulerOptions {
  std::uint32_t max_attempts = 3;                 // failures per shard before the job fails
  std::uint32_t max_losses = 10;                // worker disconnects per shard before the job fails
  std::chrono::milliseconds retry_backoff{20};  // first retry's delay (x 2 per retry)
  std::chrono::milliseconds retry_backoff_max{2000};  // ... capped; each jittered to [1/2, 1]
  std::chrono::milliseconds rpc_timeout{120000};  // deadline of every EvaluateShard call
  std::uint64_t shard_size = 0;                   // sync default; 0: AutoShardSize
  std::uint64_t shards_per_slot = 4;              // auto sharding target
  bool backups = true;
  double backup_factor = 3.0;  // straggler: running > factor x the unit's median shard
  std::chrono::milliseconds backup_min_age{200};  // ... and at least this long
  std::size_t max_running_jobs = 16;              // more accepted jobs wait QUEUED
  std::uint64_t max_shards = 100'000;             // per unit, for the coordinator's own cut
  std::chrono::milliseconds tick{20};             // backup / housekeeping period
  // Several shards per call (Worker.EvaluateShards): at most this many (1: one shard per call,
  // EvaluateShard only), and only as many as fit about `call_target` of worker compute, by
  // the job's measured seconds per evaluation (docs/operations.md "Several shards per call").
  std::uint32_t max_shards_per_call = 64;  // as coordinator --max-shards-per-call
  std::chrono::microseconds call_target{10000};
  // ... and only as many as the answer fits (--max-message-mb): a count per active candidate.
  std::size_t max_call_bytes = std::size_t{64} << 20;
  JobLimits limits;                               // for re-resolving restored jobs
};

class Scheduler {
 public:
  // Production: gRPC calls to the pool's workers, the real clock, and a ticker thread that
  // calls Tick() every options.tick.
  Scheduler(WorkerPool& pool, JobStore& store, SchedulerOptions options);
  // The same scheduler on another transport and clock (a simulated cluster,
  // coordinator/sim_cluster.h), with NO ticker thread: the caller calls Tick() every
  // options.tick of `clock`'s time. `transport` and `clock` must outlive the scheduler.
  Scheduler(WorkerPool& pool, JobStore& store, SchedulerOptions options, ShardTransport& transport,
            TimeSource& clock);
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // A place for one more active job, taken atomically with the check against `max_jobs`
  // (concurrent Submits never exceed it); given back when dropped unused.
  class Reservation {
   public:
    Reservation() : owner_(nullptr) {}
    Reservation(Reservation&& other) noexcept : owner_(std::exchange(other.owner_, nullptr)) {}
    Reservation& operator=(Reservation&&) = delete;
    ~Reservation() {
      if (owner_ != nullptr) owner_->Unreserve();
    }
    explicit operator bool() const { return owner_ != nullptr; }

   private:
    friend class Scheduler;
    explicit Reservation(Scheduler* owner) : owner_(owner) {}
    Scheduler* owner_;
  };
  Reservation Reserve(std::size_t max_jobs);

  // A job accepted and persisted (QUEUED) by the service. REQUIRES: request validated; `slot`
  // from Reserve (consumed).
  void Add(const StoredJob& job, std::shared_ptr<const ResolvedJob> resolved, Reservation slot);
  // A job found unfinished in the store at startup: replays its persisted shards unit by unit
  // (the same AdaptivePlan transitions as before the crash) and queues only what is missing.
  Status Restore(const StoredJob& job);
  // Cancels a queued or running job; returns its state afterwards (nullopt: not active here).
  std::optional<v1::JobState> Cancel(const std::string& id);
  // Progress of an active job (nullopt: not active; look in the store). perturbations_done and
  // shards_done count the shards reduced so far, buffered ones included (unstored_, written at
  // the next tick's group commit): after a crash, Watch may go back by up to one tick's worth.
  std::optional<v1::ProgressEvent> Progress(const std::string& id) const;
  std::size_t ActiveJobs() const;
  // The result of a job that ended DONE while its result could not be stored yet.
  std::optional<v1::PlanResult> UnpersistedResult(const std::string& id) const;

  // A counter that changes whenever any job's progress changes; WaitForChange blocks until it
  // differs from `seen` or `timeout` passes, and returns the current value.
  std::uint64_t WaitForChange(std::uint64_t seen, std::chrono::milliseconds timeout) const;

  // Dispatches what can be dispatched (called on worker health changes, too).
  void Kick();
  // One pass of the ticker: frees finished calls, dispatches (retries whose backoff ended,
  // backups for stragglers) and writes kept job ends again. Called by the ticker thread, or
  // by the owner of a simulated clock.
  void Tick();
  // Cancels every call in flight and waits for their callbacks; jobs stay RUNNING in the store
  // so a restart resumes them. The shards reduced so far are written once; if that write fails
  // they are dropped (a restart computes them again), the jobs are not failed. Results that
  // arrive after that write are dropped too, so no unit completes and no job ends during Stop:
  // what the store holds is exactly what a restart resumes from.
  void Stop();

 private:
  struct Call;
  struct Rpc;
  struct Task;
  struct Job;
  struct Actions;  // RPCs to start / cancel once mu_ is released

  void Dispatch(Actions& actions);
  void DispatchBackups(Actions& actions);
  // One RPC carrying `tasks` (several: EvaluateShards) to `worker`, whose slot it holds.
  void Launch(Job& job, std::span<const std::size_t> tasks,
              std::shared_ptr<WorkerPool::Worker> worker, bool backup, Actions& actions);
  // How many of the job's shards like `first` one call to `worker` should carry (>= 1).
  std::size_t PackSize(const Job& job, const WorkerPool::Worker& worker, const Task& first) const;
  // Marks a copy unwanted; cancels its RPC once no shard of it is wanted.
  void CancelCopy(Call* call, Actions& actions);
  void Perform(Actions& actions);
  void Unreserve();
  // The delay before a shard's `retry`-th retry (1-based): exponential, capped, jittered.
  std::chrono::microseconds RetryDelay(std::uint32_t retry);
  void OnRpcDone(Rpc* rpc, grpc::Status status);
  // One shard of a finished RPC: its counts, or its failure and what is counted (REQUIRES:
  // mu_ held). `malformed`: the batch's answer did not match its shards (quarantine);
  // `unsupported`: the worker has no EvaluateShards (requeued, counted nowhere); `split_to` > 0:
  // the call was refused as too large (requeued, counted nowhere, in calls of at most that
  // many shards from now on); `last`: gives the RPC's worker slot back.
  void OnShardDone(Rpc& rpc, Call* call, const grpc::Status& status,
                   const v1::ShardResponse& response, bool malformed, bool unsupported,
                   std::size_t split_to, bool last, Actions& actions);
  // Makes Next() the job's current unit; `done` are shards of it already reduced (restore).
  void StartUnit(Job& job, const std::vector<const StoredShard*>& done = {});
  std::vector<IndexRange> CutSync(const Job& job, IndexRange unit, IndexRange part) const;
  void CompleteUnit(Job& job, Actions& actions);
  void Finish(Job& job);
  // Writes every buffered shard (unstored_) in one transaction; if that fails, FAILS every job
  // with a shard in it (kFailJobs), or drops the rows and leaves the jobs RUNNING (kDropRows:
  // Stop, where a restart recomputes them). REQUIRES: mu_ held.
  enum class OnWriteError { kFailJobs, kDropRows };
  void StoreShards(Actions& actions, OnWriteError on_error = OnWriteError::kFailJobs);
  void Fail(Job& job, const std::string& error, Actions& actions);
  void EndJob(Job& job, Actions& actions);  // cancels its calls, drops it from the run list
  void PromoteQueued();
  void Touch();  // bumps version_, wakes watchers
  // Keeps a job's end in memory after its write failed (REQUIRES: mu_ held).
  void RememberUnpersisted(const StoredJob& job, std::optional<v1::PlanResult> result,
                           const Status& write);
  void RetryUnpersisted();  // REQUIRES: mu_ held
  void Run();    // ticker thread
  double NowUnix() const;  // clock_'s system time, seconds since the epoch

  WorkerPool& pool_;
  JobStore& store_;
  const SchedulerOptions options_;
  GrpcShardTransport grpc_transport_;  // the production transport_
  ShardTransport& transport_;
  TimeSource& clock_;

  mutable std::mutex mu_;
  mutable std::condition_variable changed_;            // progress changed (watchers)
  std::condition_variable stop_cv_;                    // wakes the ticker early on Stop()
  std::map<std::string, std::unique_ptr<Job>> jobs_;   // active (queued or running); guarded by mu_
  std::vector<std::string> running_;                   // round-robin order; guarded by mu_
  std::deque<std::string> queued_;                     // guarded by mu_
  std::size_t rr_ = 0;                                 // next job to serve; guarded by mu_
  std::size_t reserved_ = 0;  // Reserve()d, not yet Add()ed; guarded by mu_
  std::uint64_t version_ = 0;                          // guarded by mu_
  std::uint64_t next_shard_id_ = 1;                    // guarded by mu_
  std::uint64_t jitter_state_ = 0x9e3779b97f4a7c15ULL;  // backoff jitter; guarded by mu_
  std::map<Rpc*, std::shared_ptr<Rpc>> rpcs_;          // in flight; guarded by mu_
  std::vector<std::shared_ptr<Rpc>> finished_rpcs_;    // freed by the ticker; guarded by mu_
  // Workers that answered EvaluateShards UNIMPLEMENTED (an earlier version), with their
  // Worker::batch_epoch then: single shards only, until a later probe reports batches again
  // (the epoch moved: upgraded in place). Guarded by mu_.
  std::unordered_map<std::string, std::uint32_t> single_only_;
  bool stopping_ = false;                              // guarded by mu_
  struct Unpersisted {
    StoredJob job;                         // state, error, finished_unix, q_star as they are
    std::optional<v1::PlanResult> result;  // DONE
  };
  std::map<std::string, Unpersisted> unpersisted_;  // ended, not yet stored; guarded by mu_
  // Reduced shards not yet written (the next StoreShards writes them); their units cannot
  // complete before. Guarded by mu_.
  std::vector<ShardRow> unstored_;
  std::chrono::steady_clock::time_point next_persist_retry_{};  // guarded by mu_
  std::thread ticker_;
};

}  // namespace tolgrasp::coordinator
