#include "coordinator/scheduler.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <unordered_set>

#include "coordinator/metrics.h"
#include "coordinator/sharding.h"
#include "proto/drain.h"
#include "proto/job_digest.h"
#include "proto/log.h"

namespace tolgrasp::coordinator {
namespace {

using Clock = std::chrono::steady_clock;  // the type of TimeSource's time points

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string RangeText(IndexRange r) {
  std::string text = "[";  // appended: operator+ chains trip GCC 12's false -Wrestrict
  text.append(std::to_string(r.begin)).append(", ").append(std::to_string(r.end)).append(")");
  return text;
}

std::string CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    default:
      return "code " + std::to_string(static_cast<int>(code));
  }
}

// Reduced shards buffered before a group commit is forced between ticks: bounds the memory and
// the length of one transaction (a few ms) at high completion rates.
constexpr std::size_t kMaxUnstoredShards = 1024;

ShardCounts Zero(std::size_t active) {
  ShardCounts counts;
  counts.successes.assign(active, 0);
  return counts;
}

}  // namespace

// One copy of one shard in flight, inside the Rpc that carries it.
struct Scheduler::Call {
  Rpc* rpc = nullptr;
  std::size_t task = 0;
  IndexRange range;
  std::uint64_t shard_id = 0;  // ShardRequest.shard / BatchShard.shard
  bool backup = false;
  bool cancelled = false;  // cancelled by us (the result is not wanted); guarded by mu_
};

// One call on the wire: EvaluateShard with one shard, or EvaluateShards with several of one
// job's unit (Dispatch packs them: PackSize). Its calls share its worker slot, its deadline and
// its fate on the wire (a lost connection loses all of them; each is then rescheduled alone).
struct Scheduler::Rpc {
  std::string job_id;
  std::uint64_t unit = 0;
  std::shared_ptr<WorkerPool::Worker> worker;
  grpc::ClientContext context;
  bool batch = false;
  bool carried_spec = false;  // the job's spec went with it (not only its name)
  v1::ShardRequest request;   // !batch
  v1::ShardResponse response;
  v1::ShardBatchRequest batch_request;  // batch
  v1::ShardBatchResponse batch_response;
  Clock::time_point start;
  // Sized at launch and never resized: Task::copies point into it.
  std::vector<Call> calls;
  std::size_t cancelled = 0;  // calls cancelled by us; the RPC is cancelled once all are
};

struct Scheduler::Task {
  enum class State { kPending, kRunning, kDone, kDropped };
  IndexRange range;
  State state = State::kPending;
  std::uint32_t failures = 0;          // of the shard itself: towards max_attempts
  std::uint32_t losses = 0;            // with its worker (disconnect): towards max_losses
  std::uint32_t requeues = 0;          // handed back by a draining worker: not counted
  Clock::time_point not_before{};      // retry backoff: not dispatched before this
  std::vector<std::string> failed_on;  // worker addresses, to retry elsewhere
  std::uint32_t spec_resends = 0;      // sent again with the spec after "job unknown"
  // Most shards in a call with this one (0: no bound): halved each time a call of it was
  // refused as too large (RESOURCE_EXHAUSTED), so it goes in ever smaller calls, finally alone.
  std::size_t pack_limit = 0;
  // Answered "job unknown": the next launch carries the spec whatever the worker (the one
  // Dispatch picks may be another, believed to hold the job and as likely to have lost it), so a
  // shard bounces at most once per "job unknown" and never name-only twice in a row.
  bool spec_next = false;
  std::vector<Call*> copies;           // in flight (owned by their Rpc, in rpcs_)
  Clock::time_point first_start;
  bool backed_up = false;
  std::string last_error;
};

struct Scheduler::Job {
  Job(StoredJob s, std::shared_ptr<const ResolvedJob> r)
      : stored(std::move(s)),
        resolved(std::move(r)),
        plan(resolved->model.candidates.size(), resolved->schedule),
        first_k(stored.request.mode() == v1::COLLECTION_MODE_FIRST_K),
        n(stored.request.shards()),
        k(stored.request.first()),
        job_hash(JobDigest(stored.request.job())) {}

  StoredJob stored;
  std::shared_ptr<const ResolvedJob> resolved;
  AdaptivePlan plan;
  const bool first_k;
  const std::uint32_t n, k;  // first-k: shards per unit, shards reduced per unit
  // The job's name on the wire (ShardRequest.job_hash): shards carry it instead of the spec
  // once a worker has been sent the spec (docs/operations.md "Shards name their job").
  const std::string job_hash;
  std::unordered_set<std::string> spec_sent;  // worker addresses that were sent the spec
  // ... that need it on every shard: older ones, and those that twice answered "job unknown"
  // after a call that carried the spec came back ok (--cache-mb 0, a spec larger than the cache,
  // LRU thrashing): naming the job to them again would only bounce.
  std::unordered_set<std::string> spec_always;
  std::unordered_set<std::string> spec_held;  // ... that answered ok a call carrying the spec
  std::unordered_set<std::string> spec_lost;  // ... that then answered "job unknown" once

  std::uint64_t unit_index = 0;  // units completed so far = index of the current one
  WorkUnit unit;
  v1::ShardRequest unit_request;  // job id, job_hash and active list of the unit; no spec
  std::vector<Task> tasks;
  std::deque<std::size_t> pending;
  std::uint32_t needed = 0;  // shards to reduce before the unit is complete
  std::uint32_t unit_done = 0;
  ShardCounts unit_counts;
  std::uint64_t unit_perturbations_done = 0;
  std::vector<double> unit_durations;  // seconds, shards of this unit that came back
  std::vector<IndexRange> used;        // first-k: every reduced range so far
  std::uint32_t retried = 0;
  std::vector<std::string> workers_used;
  // Worker compute seconds per evaluation (one perturbation x one active candidate), a moving
  // average over the shards that came back (0: none yet); PackSize's estimate of a shard.
  double seconds_per_evaluation = 0;
  // Copies in Task::copies of the current unit's tasks (Progress's shards_in_flight), kept
  // with them so Progress is O(1), not O(tasks), per Watch event.
  std::size_t copies_in_flight = 0;
};

struct Scheduler::Actions {
  std::vector<std::shared_ptr<Rpc>> start;
  std::vector<std::shared_ptr<Rpc>> cancel;
};

Scheduler::Scheduler(WorkerPool& pool, JobStore& store, SchedulerOptions options)
    : pool_(pool),
      store_(store),
      options_(std::move(options)),
      transport_(grpc_transport_),
      clock_(RealClock()),
      ticker_([this] { Run(); }) {}

Scheduler::Scheduler(WorkerPool& pool, JobStore& store, SchedulerOptions options,
                     ShardTransport& transport, TimeSource& clock)
    : pool_(pool),
      store_(store),
      options_(std::move(options)),
      transport_(transport),
      clock_(clock) {}

double Scheduler::NowUnix() const {
  return std::chrono::duration<double>(clock_.SystemNow().time_since_epoch()).count();
}

Scheduler::~Scheduler() { Stop(); }

void Scheduler::Touch() {
  ++version_;
  changed_.notify_all();
}

std::uint64_t Scheduler::WaitForChange(std::uint64_t seen,
                                       std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mu_);
  changed_.wait_for(lock, timeout, [&] { return version_ != seen || stopping_; });
  return version_;
}

std::size_t Scheduler::ActiveJobs() const {
  std::lock_guard lock(mu_);
  return jobs_.size();
}

Scheduler::Reservation Scheduler::Reserve(std::size_t max_jobs) {
  std::lock_guard lock(mu_);
  if (jobs_.size() + reserved_ >= max_jobs) return Reservation();
  ++reserved_;
  return Reservation(this);
}

void Scheduler::Unreserve() {
  std::lock_guard lock(mu_);
  --reserved_;
}

void Scheduler::Add(const StoredJob& stored, std::shared_ptr<const ResolvedJob> resolved,
                    Reservation slot) {
  Actions actions;
  // Built before taking mu_: the copy of the request and the plan's per-candidate state are
  // proportional to the job, and mu_ serialises every job's dispatch.
  auto job = std::make_unique<Job>(stored, std::move(resolved));
  // So is cutting its first unit into tasks (up to --max-shards of them): done here, outside
  // mu_, when the job is likely to run at once (StartUnit touches only this job, not yet
  // shared, and the pool, which locks itself). A queued job is cut when it is promoted.
  bool runs_now = false;
  {
    std::lock_guard lock(mu_);
    runs_now = running_.size() < options_.max_running_jobs && queued_.empty();
  }
  if (runs_now) StartUnit(*job);
  {
    std::lock_guard lock(mu_);
    if (slot) {
      slot.owner_ = nullptr;  // the reservation becomes this job
      --reserved_;
    }
    const std::string id = stored.id;
    jobs_.emplace(id, std::move(job));
    queued_.push_back(id);
    PromoteQueued();
    Touch();
    Dispatch(actions);
  }
  Perform(actions);
}

void Scheduler::PromoteQueued() {
  while (!queued_.empty() && running_.size() < options_.max_running_jobs && !stopping_) {
    Job& job = *jobs_.at(queued_.front());
    queued_.pop_front();
    if (job.stored.started_unix == 0) job.stored.started_unix = NowUnix();
    job.stored.state = v1::JOB_STATE_RUNNING;
    if (Status s = store_.SetRunning(job.stored.id, job.stored.started_unix); !s.ok()) {
      log::Event("coordinator", "database write failed", {{"job", job.stored.id}, {"error", s.message()}});
    }
    running_.push_back(job.stored.id);
    if (job.tasks.empty()) StartUnit(job);
  }
}

std::vector<IndexRange> Scheduler::CutSync(const Job& job, IndexRange unit, IndexRange part) const {
  const v1::SubmitRequest& r = job.stored.request;
  std::uint64_t size = r.shard_size();
  if (size == 0 && r.shards() > 0) size = (unit.size() + r.shards() - 1) / r.shards();
  if (size == 0) size = options_.shard_size;
  if (size == 0) {
    size = AutoShardSize(unit.size(), std::max<std::uint32_t>(1, pool_.TotalSlots()),
                         options_.shards_per_slot);
  }
  // The coordinator's own cut (--shard-size, automatic) obeys --max-shards like a client's
  // (admission.h), so no unit ever holds more tasks than that.
  if (options_.max_shards > 0) {
    size = std::max(size, (unit.size() + options_.max_shards - 1) / options_.max_shards);
  }
  return SplitBySize(part, size);
}

void Scheduler::StartUnit(Job& job, const std::vector<const StoredShard*>& done) {
  job.unit = job.plan.Next();
  job.unit_request.Clear();
  job.unit_request.set_job_id(job.stored.id);
  job.unit_request.set_job_hash(job.job_hash);
  // An empty active list means all candidates: round 0 of a dense set would otherwise carry
  // every index in every shard.
  if (job.unit.active.size() != job.resolved->model.candidates.size()) {
    job.unit_request.mutable_active()->Assign(job.unit.active.begin(), job.unit.active.end());
  }
  job.unit_counts = Zero(job.unit.active.size());
  job.unit_done = 0;
  job.unit_perturbations_done = 0;
  job.unit_durations.clear();
  job.tasks.clear();
  job.pending.clear();
  job.copies_in_flight = 0;  // those of the unit before are no longer its tasks'

  std::vector<IndexRange> done_ranges;
  for (const StoredShard* s : done) done_ranges.push_back(s->range);
  std::vector<IndexRange> ranges;
  if (job.first_k) {
    ranges = SplitEven(job.unit.range, job.n);
    job.needed = std::min<std::uint32_t>(job.k, static_cast<std::uint32_t>(ranges.size()));
  } else {
    ranges = done_ranges;
    for (IndexRange part : Uncovered(job.unit.range, done_ranges)) {
      for (IndexRange r : CutSync(job, job.unit.range, part)) ranges.push_back(r);
    }
    std::sort(ranges.begin(), ranges.end(),
              [](const IndexRange& a, const IndexRange& b) { return a.begin < b.begin; });
    job.needed = static_cast<std::uint32_t>(ranges.size());
  }
  // Under mu_: linear in the unit's shards, which admission bounds by --max-shards (a map,
  // not a search per task, finds the stored ones on a restore).
  job.tasks.reserve(ranges.size());
  for (IndexRange r : ranges) job.tasks.emplace_back().range = r;
  std::map<std::uint64_t, const StoredShard*> done_at;  // by range begin
  for (const StoredShard* s : done) done_at.emplace(s->range.begin, s);
  for (std::size_t t = 0; t < job.tasks.size(); ++t) {
    Task& task = job.tasks[t];
    const auto it = done_at.find(task.range.begin);
    if (it != done_at.end() && it->second->range.end == task.range.end) {
      task.state = Task::State::kDone;
      job.unit_counts.Add(it->second->counts);
      job.unit_perturbations_done += it->second->counts.evaluated;
      ++job.unit_done;
      if (job.first_k) job.used.push_back(task.range);
    } else {
      job.pending.push_back(t);
    }
  }
}

Status Scheduler::Restore(const StoredJob& stored) {
  Result<ResolvedJob> resolved = ResolveJob(stored.request.job(), options_.limits);
  if (!resolved.ok()) {
    const std::string error = "cannot resume: " + resolved.status().message();
    (void)store_.SetEnded(stored.id, v1::JOB_STATE_FAILED, NowUnix(), error);
    return Status::InvalidArgument(error);
  }
  Result<std::vector<StoredShard>> shards = store_.LoadShards(stored.id);
  if (!shards.ok()) return shards.status();

  Actions actions;
  std::size_t replayed = 0, units = 0;
  {
    std::lock_guard lock(mu_);
    auto owned = std::make_unique<Job>(
        stored, std::make_shared<const ResolvedJob>(std::move(resolved).value()));
    Job& job = *owned;
    const std::vector<StoredShard>& all = shards.value();
    std::size_t i = 0;
    bool partial = false;
    while (!job.plan.done()) {
      const WorkUnit unit = job.plan.Next();
      std::vector<const StoredShard*> group;
      for (; i < all.size() && all[i].unit == job.unit_index; ++i) {
        const StoredShard& s = all[i];
        if (s.counts.successes.size() != unit.active.size() || s.range.begin < unit.range.begin ||
            s.range.end > unit.range.end) {
          const std::string error = "cannot resume: stored shard " + RangeText(s.range) +
                                    " of unit " + std::to_string(s.unit) +
                                    " does not match the job (database from another version?)";
          (void)store_.SetEnded(stored.id, v1::JOB_STATE_FAILED, NowUnix(), error);
          return Status::Internal(error);
        }
        group.push_back(&s);
      }
      std::vector<IndexRange> ranges;
      for (const StoredShard* s : group) ranges.push_back(s->range);
      const bool complete =
          job.first_k
              ? group.size() >= std::min<std::size_t>(job.k, SplitEven(unit.range, job.n).size())
              : !group.empty() && Uncovered(unit.range, ranges).empty();
      if (!complete) {
        // This unit is the one that was running: keep what came back, queue the rest.
        job.stored.state = v1::JOB_STATE_QUEUED;
        StartUnit(job, group);
        replayed += group.size();
        partial = true;
        break;
      }
      ShardCounts sum = Zero(unit.active.size());
      std::size_t taken = 0;
      for (const StoredShard* s : group) {
        if (job.first_k && taken == job.k) break;
        sum.Add(s->counts);
        if (job.first_k) job.used.push_back(s->range);
        if (std::find(job.workers_used.begin(), job.workers_used.end(), s->worker) ==
            job.workers_used.end()) {
          job.workers_used.push_back(s->worker);
        }
        ++taken;
      }
      replayed += taken;
      job.plan.Complete(sum);
      ++job.unit_index;
      ++units;
    }
    const std::string id = stored.id;
    jobs_.emplace(id, std::move(owned));
    Job& placed = *jobs_.at(id);
    if (!partial && placed.plan.done()) {
      // Every shard was stored but the result was not: finish now.
      running_.push_back(id);
      Finish(placed);
      EndJob(placed, actions);
    } else {
      queued_.push_back(id);
      PromoteQueued();
    }
    Touch();
    Dispatch(actions);
  }
  Perform(actions);
  log::Event("coordinator", "resumed: units and shards replayed from the database",
             {{"job", stored.id}, {"units", std::to_string(units)},
              {"shards", std::to_string(replayed)}});
  return Status::Ok();
}

std::optional<v1::JobState> Scheduler::Cancel(const std::string& id) {
  Actions actions;
  {
    std::lock_guard lock(mu_);
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return std::nullopt;
    Job& job = *it->second;
    job.stored.state = v1::JOB_STATE_CANCELLED;
    job.stored.error = "cancelled by a client";
    job.stored.finished_unix = NowUnix();
    if (Status s = store_.SetEnded(id, v1::JOB_STATE_CANCELLED, job.stored.finished_unix,
                                   job.stored.error);
        !s.ok()) {
      RememberUnpersisted(job.stored, std::nullopt, s);
    }
    EndJob(job, actions);
    Touch();
    Dispatch(actions);
  }
  Perform(actions);
  return v1::JOB_STATE_CANCELLED;
}

std::optional<v1::ProgressEvent> Scheduler::Progress(const std::string& id) const {
  std::lock_guard lock(mu_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) {
    auto ended = unpersisted_.find(id);
    if (ended == unpersisted_.end()) return std::nullopt;
    const StoredJob& job = ended->second.job;
    v1::ProgressEvent event;
    event.set_job_id(id);
    event.set_state(job.state);
    event.set_q_star(job.q_star);
    event.set_message(job.error);
    if (ended->second.result) {
      event.set_perturbations_done(ended->second.result->perturbations_evaluated());
      event.set_perturbations_total(ended->second.result->perturbations_evaluated());
    }
    return event;
  }
  const Job& job = *it->second;
  v1::ProgressEvent event;
  event.set_job_id(id);
  event.set_state(job.stored.state);
  event.set_round(job.unit.round + 1);
  event.set_rounds(
      static_cast<std::uint32_t>(job.resolved->schedule.perturbations_per_round.size()));
  if (job.unit.confirmation) {  // the held-out unit: its own progress, after the last round
    event.set_round(event.rounds());
    event.set_perturbations_done(job.unit_perturbations_done);
    event.set_perturbations_total(job.unit.range.size());
    event.set_message("confirming the top " + std::to_string(job.unit.active.size()) +
                      " on fresh perturbations");
  } else {
    event.set_perturbations_done(job.plan.perturbations_done() + job.unit_perturbations_done);
    event.set_perturbations_total(job.plan.perturbations_total());
  }
  event.set_shards_done(job.unit_done);
  event.set_shards_total(job.needed);
  event.set_shards_in_flight(static_cast<std::uint32_t>(job.copies_in_flight));
  event.set_shards_retried(job.retried);
  event.set_workers(pool_.HealthyCount());
  event.set_active_candidates(static_cast<std::uint32_t>(job.unit.active.size()));
  event.set_q_star(job.plan.q_star());
  if (job.stored.state == v1::JOB_STATE_QUEUED) {
    event.set_message("queued behind " + std::to_string(running_.size()) + " running jobs");
  } else if (event.workers() == 0) {
    event.set_message("waiting for a healthy worker");
  }
  return event;
}

void Scheduler::Dispatch(Actions& actions) {
  if (stopping_) return;
  // How far into a job's pending queue to look for a shard that can go now: retried shards
  // (in backoff, or waiting for a worker other than where they failed) sit at the front.
  constexpr std::size_t kScan = 64;
  const Clock::time_point now = clock_.Now();
  // A shard that failed or was lost before: sent alone in its call from then on.
  const auto retried = [](const Task& task) { return task.failures + task.losses > 0; };
  for (;;) {
    if (pool_.FreeSlots() == 0) return;
    bool launched = false;
    const std::size_t count = running_.size();
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t index = (rr_ + i) % count;
      Job& job = *jobs_.at(running_[index]);
      std::shared_ptr<WorkerPool::Worker> worker;
      std::size_t at = 0;
      const std::size_t scan = std::min(job.pending.size(), kScan);
      for (; at < scan; ++at) {
        const Task& task = job.tasks[job.pending[at]];
        if (task.not_before > now) continue;
        worker = pool_.Acquire(task.failed_on, WorkerPool::Avoid::kUnlessOnly);
        if (worker) break;
        if (task.failed_on.empty()) return;  // no free slot anywhere
      }
      if (!worker) continue;  // nothing of this job can go now
      std::vector<std::size_t> batch{job.pending[at]};
      job.pending.erase(job.pending.begin() + static_cast<std::ptrdiff_t>(at));
      // More of the job's ready shards into the same call when they are small (PackSize): those
      // out of backoff that never failed on this worker, taken in queue order. A shard that
      // already failed or was lost goes alone: a call's failure (a crash, its deadline) charges
      // every shard in it, so a poison shard must not drag healthy ones towards the limits (nor
      // have the job's error name one of them).
      const Task& first = job.tasks[batch.front()];
      std::size_t pack = retried(first) ? 1 : PackSize(job, *worker, first);
      if (first.pack_limit > 0) pack = std::min(pack, first.pack_limit);
      for (std::size_t p = 0; batch.size() < pack && p < job.pending.size() && p < kScan;) {
        const Task& task = job.tasks[job.pending[p]];
        if (task.not_before <= now && !retried(task) &&
            (task.pack_limit == 0 || task.pack_limit >= pack) &&
            std::find(task.failed_on.begin(), task.failed_on.end(), worker->address) ==
                task.failed_on.end()) {
          batch.push_back(job.pending[p]);
          job.pending.erase(job.pending.begin() + static_cast<std::ptrdiff_t>(p));
        } else {
          ++p;
        }
      }
      Launch(job, batch, std::move(worker), false, actions);
      rr_ = (index + 1) % count;
      launched = true;
      break;
    }
    if (!launched) break;
  }
  DispatchBackups(actions);
}

std::size_t Scheduler::PackSize(const Job& job, const WorkerPool::Worker& worker,
                                const Task& first) const {
  if (options_.max_shards_per_call <= 1 || job.seconds_per_evaluation <= 0) return 1;
  const std::uint32_t worker_max = worker.max_batch_shards.load(std::memory_order_relaxed);
  if (worker_max <= 1) return 1;
  if (const auto it = single_only_.find(worker.address);
      it != single_only_.end() &&
      it->second == worker.batch_epoch.load(std::memory_order_relaxed)) {
    return 1;
  }
  // By time: the call should last about --call-target-ms of the worker's compute, so a call
  // of small shards costs the scheduler's decisions (backups, first-k, a lost worker) no more
  // than one ordinary shard does.
  const double shard_seconds = job.seconds_per_evaluation * static_cast<double>(first.range.size()) *
                               static_cast<double>(std::max<std::size_t>(1, job.unit.active.size()));
  const double target = std::chrono::duration<double>(options_.call_target).count();
  const double by_time = shard_seconds > 0 ? std::floor(target / shard_seconds) : 1e18;
  // By spread: never more than the ready shards per free slot (this call's included), so
  // packing does not leave other slots idle while one call holds the work.
  const std::size_t free_slots = static_cast<std::size_t>(pool_.FreeSlots()) + 1;
  const std::size_t by_spread = (job.pending.size() + 1 + free_slots - 1) / free_slots;
  // By size: the answer holds a count per active candidate, each at most the range's size (a
  // varint), for every shard; half the message limit leaves room for the rest.
  std::size_t count_bytes = 1;
  for (std::uint64_t v = first.range.size(); v >= 0x80; v >>= 7) ++count_bytes;
  const std::size_t shard_bytes = 64 + count_bytes * std::max<std::size_t>(1, job.unit.active.size());
  // The limit is the smaller of ours and the worker's (InfoResponse.max_message_bytes).
  std::size_t call_bytes = options_.max_call_bytes;
  if (const std::uint64_t theirs = worker.max_message_bytes.load(std::memory_order_relaxed);
      theirs > 0 && theirs < call_bytes) {
    call_bytes = static_cast<std::size_t>(theirs);
  }
  const std::size_t by_size = std::max<std::size_t>(1, call_bytes / 2 / shard_bytes);
  std::size_t pack =
      std::min<std::size_t>({options_.max_shards_per_call, worker_max, by_spread, by_size});
  if (by_time < static_cast<double>(pack)) pack = static_cast<std::size_t>(std::max(1.0, by_time));
  return std::max<std::size_t>(1, pack);
}

std::chrono::microseconds Scheduler::RetryDelay(std::uint32_t retry) {
  const double base = std::chrono::duration<double, std::micro>(options_.retry_backoff).count();
  const double cap = std::chrono::duration<double, std::micro>(options_.retry_backoff_max).count();
  const double delay =
      std::min(cap, base * std::ldexp(1.0, static_cast<int>(std::min(retry, 30u)) - 1));
  // xorshift64*: jitter only, no need for quality or a lock of its own.
  jitter_state_ ^= jitter_state_ >> 12;
  jitter_state_ ^= jitter_state_ << 25;
  jitter_state_ ^= jitter_state_ >> 27;
  const double u = static_cast<double>((jitter_state_ * 0x2545F4914F6CDD1DULL) >> 11) * 0x1.0p-53;
  return std::chrono::microseconds(static_cast<std::int64_t>(delay * (0.5 + 0.5 * u)));
}

void Scheduler::DispatchBackups(Actions& actions) {
  if (!options_.backups) return;
  const Clock::time_point now = clock_.Now();
  for (const std::string& id : running_) {
    Job& job = *jobs_.at(id);
    // Only once a sync unit has nothing left to dispatch, and with a time to compare to.
    if (job.first_k || !job.pending.empty() || job.unit_durations.empty()) continue;
    std::vector<double> durations = job.unit_durations;
    std::nth_element(durations.begin(),
                     durations.begin() + static_cast<std::ptrdiff_t>(durations.size() / 2),
                     durations.end());
    const double threshold =
        std::max(std::chrono::duration<double>(options_.backup_min_age).count(),
                 options_.backup_factor * durations[durations.size() / 2]);
    for (std::size_t t = 0; t < job.tasks.size(); ++t) {
      Task& task = job.tasks[t];
      if (task.state != Task::State::kRunning || task.copies.size() != 1 || task.backed_up ||
          Seconds(now - task.first_start) < threshold) {
        continue;
      }
      std::shared_ptr<WorkerPool::Worker> worker =
          pool_.Acquire({task.copies.front()->rpc->worker->address}, true);
      if (!worker) return;  // no other worker has a free slot
      task.backed_up = true;
      log::Event("coordinator",
                 "straggler on " + task.copies.front()->rpc->worker->address + ": backup copy on " +
                     worker->address,
                 {{"job", id},
                  {"shard", RangeText(task.range)},
                  {"worker", worker->address},
                  {"running_seconds", std::to_string(Seconds(now - task.first_start))}});
      const std::size_t one[] = {t};
      Launch(job, one, std::move(worker), true, actions);
    }
  }
}

void Scheduler::Launch(Job& job, std::span<const std::size_t> task_indices,
                       std::shared_ptr<WorkerPool::Worker> worker, bool backup,
                       Actions& actions) {
  auto rpc = std::make_shared<Rpc>();
  rpc->job_id = job.stored.id;
  rpc->unit = job.unit_index;
  rpc->worker = std::move(worker);
  rpc->batch = task_indices.size() > 1;
  // The name, the ranges and the active list: O(active), never O(part). The whole spec goes
  // only to a worker not yet sent it for this job (or that said it lost it: OnRpcDone).
  const std::string& address = rpc->worker->address;
  const bool spec_first = job.spec_sent.insert(address).second;
  // A worker without a job cache (--cache-mb 0) would answer every name-only shard "job
  // unknown": it gets the spec every time, with no bounce.
  bool spec = spec_first || job.spec_always.contains(address) ||
              rpc->worker->caches_no_job.load(std::memory_order_relaxed);
  for (std::size_t t : task_indices) {
    spec = spec || job.tasks[t].spec_next;
    job.tasks[t].spec_next = false;
  }
  rpc->carried_spec = spec;
  rpc->context.set_deadline(clock_.SystemNow() + options_.rpc_timeout);
  rpc->start = clock_.Now();
  rpc->calls.resize(task_indices.size());
  if (rpc->batch) {
    v1::ShardBatchRequest& r = rpc->batch_request;
    r.set_job_id(job.stored.id);
    r.set_job_hash(job.job_hash);
    if (spec) *r.mutable_job() = job.stored.request.job();
    *r.mutable_active() = job.unit_request.active();
    r.mutable_shards()->Reserve(static_cast<int>(task_indices.size()));
  } else {
    rpc->request = job.unit_request;
    if (spec) *rpc->request.mutable_job() = job.stored.request.job();
  }
  for (std::size_t i = 0; i < task_indices.size(); ++i) {
    Task& task = job.tasks[task_indices[i]];
    Call& call = rpc->calls[i];
    call.rpc = rpc.get();
    call.task = task_indices[i];
    call.range = task.range;
    call.shard_id = next_shard_id_++;
    call.backup = backup;
    if (rpc->batch) {
      v1::BatchShard* shard = rpc->batch_request.add_shards();
      shard->set_shard(call.shard_id);
      shard->mutable_range()->set_begin(task.range.begin);
      shard->mutable_range()->set_end(task.range.end);
    } else {
      rpc->request.set_shard(call.shard_id);
      rpc->request.mutable_range()->set_begin(task.range.begin);
      rpc->request.mutable_range()->set_end(task.range.end);
    }
    if (task.state == Task::State::kPending) {
      task.state = Task::State::kRunning;
      task.first_start = rpc->start;
    }
    task.copies.push_back(&call);
    ++job.copies_in_flight;
    metrics::ShardDispatched(backup);
  }
  rpcs_.emplace(rpc.get(), rpc);
  actions.start.push_back(std::move(rpc));
}

void Scheduler::CancelCopy(Call* call, Actions& actions) {
  if (call->cancelled) return;
  call->cancelled = true;
  // One RPC carries all its shards: it is cancelled when none of them is wanted any more (a
  // shard cancelled alone, e.g. the losing copy of a backup, runs on and is ignored).
  if (++call->rpc->cancelled == call->rpc->calls.size()) {
    const auto it = rpcs_.find(call->rpc);
    if (it != rpcs_.end()) actions.cancel.push_back(it->second);  // else: it has just ended
  }
}

void Scheduler::Perform(Actions& actions) {
  for (auto& rpc : actions.start) {
    Rpc* raw = rpc.get();
    auto done = [this, raw](grpc::Status status) { OnRpcDone(raw, std::move(status)); };
    if (raw->batch) {
      transport_.StartBatch(*raw->worker, &raw->context, &raw->batch_request,
                            &raw->batch_response, std::move(done));
    } else {
      transport_.Start(*raw->worker, &raw->context, &raw->request, &raw->response,
                       std::move(done));
    }
  }
  for (auto& rpc : actions.cancel) transport_.Cancel(&rpc->context);
}

void Scheduler::OnRpcDone(Rpc* rpc, grpc::Status status) {
  Actions actions;
  {
    std::lock_guard lock(mu_);
    auto owned = rpcs_.find(rpc);
    finished_rpcs_.push_back(std::move(owned->second));
    rpcs_.erase(owned);
    // A worker without EvaluateShards (an earlier version) is sent single shards from now on;
    // the shards of this call go again at once, counted nowhere.
    const bool unsupported = rpc->batch && status.error_code() == grpc::StatusCode::UNIMPLEMENTED;
    if (unsupported && [&] {
          const std::uint32_t epoch = rpc->worker->batch_epoch.load(std::memory_order_relaxed);
          const auto [it, inserted] = single_only_.try_emplace(rpc->worker->address, epoch);
          if (inserted || it->second == epoch) return inserted;
          it->second = epoch;  // answered batches again since, and now UNIMPLEMENTED again
          return true;
        }()) {
      log::Event("coordinator",
                 "worker has no EvaluateShards (an earlier version): single shards from now on",
                 {{"worker", rpc->worker->address}});
    }
    // A call of several shards refused as too large (its answer would exceed the worker's
    // --max-message-mb, or more shards than its --max-batch-shards): not the shards' fault.
    // They go again at once, counted nowhere, in calls of at most half as many (finally alone,
    // as EvaluateShard, whose own RESOURCE_EXHAUSTED is an ordinary failure).
    std::size_t split_to = 0;
    if (rpc->batch && status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      split_to = std::max<std::size_t>(1, rpc->calls.size() / 2);
      log::Event("coordinator", "call too large for its worker: split and sent again",
                 {{"job", rpc->job_id},
                  {"worker", rpc->worker->address},
                  {"shards", std::to_string(rpc->calls.size())},
                  {"split_to", std::to_string(split_to)},
                  {"error", status.error_message()}});
    }
    // A batch answered OK must answer every shard it was given, in order.
    const bool batch_malformed =
        rpc->batch && status.ok() &&
        (rpc->batch_response.results_size() != static_cast<int>(rpc->calls.size()) ||
         !std::equal(rpc->calls.begin(), rpc->calls.end(), rpc->batch_response.results().begin(),
                     [](const Call& c, const v1::ShardResult& r) { return c.shard_id == r.shard(); }));
    static const v1::ShardResponse kNoResponse;
    for (std::size_t i = 0; i < rpc->calls.size(); ++i) {
      Call* call = &rpc->calls[i];
      grpc::Status shard_status = status;
      const v1::ShardResponse* response = &rpc->response;
      if (rpc->batch) {
        response = &kNoResponse;
        if (status.ok() && !batch_malformed) {
          const v1::ShardResult& result = rpc->batch_response.results(static_cast<int>(i));
          if (result.code() != 0) {
            shard_status = grpc::Status(static_cast<grpc::StatusCode>(result.code()),
                                        result.message());
          } else {
            response = &result.response();
          }
        }
      }
      OnShardDone(*rpc, call, shard_status, *response, batch_malformed, unsupported, split_to,
                  /*last=*/i + 1 == rpc->calls.size(), actions);
    }
    Touch();
    Dispatch(actions);
  }
  Perform(actions);
}

void Scheduler::OnShardDone(Rpc& rpc, Call* call, const grpc::Status& status,
                            const v1::ShardResponse& response, bool malformed, bool unsupported,
                            std::size_t split_to, bool last, Actions& actions) {
  {
    auto it = jobs_.find(rpc.job_id);
    if (stopping_ && it != jobs_.end() && rpc.unit == it->second->unit_index) {
      // No dangling copy after Stop.
      it->second->copies_in_flight -= std::erase(it->second->tasks[call->task].copies, call);
    }
    // After Stop's write nothing is reduced any more (it would be dropped, or complete a unit
    // and end a job during Stop): the restart resumes from what the store holds. (Checked per
    // shard: an earlier shard of the same call may have completed the unit or ended the job.)
    Job* job_ptr = !stopping_ && it != jobs_.end() &&
                           it->second->stored.state == v1::JOB_STATE_RUNNING &&
                           rpc.unit == it->second->unit_index
                       ? it->second.get()
                       : nullptr;
    if (unsupported || split_to > 0) {
      pool_.Record(rpc.worker, WorkerPool::Outcome::kCancelled, last);
      if (job_ptr == nullptr) return;
      Task& task = job_ptr->tasks[call->task];
      if (split_to > 0) {
        task.pack_limit = task.pack_limit == 0 ? split_to : std::min(task.pack_limit, split_to);
      }
      job_ptr->copies_in_flight -= std::erase(task.copies, call);
      if (rpc.carried_spec) job_ptr->spec_sent.erase(rpc.worker->address);
      if (rpc.carried_spec) task.spec_next = true;
      if (task.state == Task::State::kRunning && task.copies.empty() && !call->cancelled) {
        task.state = Task::State::kPending;
        task.backed_up = false;
        job_ptr->pending.push_front(call->task);
      }
      return;
    }
    bool ok = status.ok() && !malformed;
    bool implausible = malformed;  // a worker that answers with impossible counts is quarantined
    std::string failure;
    if (malformed) {
      failure = rpc.worker->address + ": implausible batch answer (" +
                std::to_string(rpc.batch_response.results_size()) + " results for " +
                std::to_string(rpc.calls.size()) + " shards, or not in their order)";
    }
    if (ok) {
      const v1::ShardResponse& r = response;
      const std::uint64_t range_size = call->range.size();
      const bool sizes_ok = (job_ptr == nullptr || static_cast<std::size_t>(r.successes_size()) ==
                                                       job_ptr->unit.active.size()) &&
                            r.evaluated() == range_size && r.rejected() <= r.evaluated() &&
                            std::all_of(r.successes().begin(), r.successes().end(),
                                        [&](std::uint64_t n) {
                                          // A rejected perturbation is a failure for all.
                                          return n <= r.evaluated() - r.rejected();
                                        });
      if (!sizes_ok) {
        ok = false;
        failure = rpc.worker->address + ": implausible counts (" +
                  std::to_string(r.successes_size()) + " success counts for " +
                  (job_ptr ? std::to_string(job_ptr->unit.active.size()) : std::string("?")) +
                  " candidates, " + std::to_string(r.evaluated()) + " evaluated and " +
                  std::to_string(r.rejected()) + " rejected for a shard of " +
                  std::to_string(range_size) + ")";
        implausible = true;
      }
    } else if (!malformed) {
      failure = rpc.worker->address + ": " + CodeName(status.error_code()) + ": " +
                status.error_message();
    }
    // Whose fault: a draining worker handed the shard back; a lost one (connection gone, or
    // the call cancelled from the worker's side) is the infrastructure's; anything else is
    // the shard's own failure.
    const bool draining = !ok && IsDrainingStatus(status);
    // The worker does not hold the job the shard names (restarted, evicted): the shard goes
    // again with the spec, counted nowhere. Only for a shard sent without it, so a worker
    // cannot keep a shard bouncing.
    // A worker of an earlier version ignores the name and answers such a shard "job: missing":
    // it gets the spec with every shard of the job.
    const bool needs_spec_always = !ok && !call->cancelled && !rpc.carried_spec &&
                                   status.error_code() == grpc::StatusCode::INVALID_ARGUMENT &&
                                   status.error_message().starts_with("job: missing");
    const bool job_unknown = needs_spec_always ||
                             (!ok && !call->cancelled && !rpc.carried_spec &&
                              status.error_code() == grpc::StatusCode::FAILED_PRECONDITION &&
                              status.error_message().starts_with("job unknown: "));
    const bool lost = !ok && !draining && !call->cancelled &&
                      (status.error_code() == grpc::StatusCode::UNAVAILABLE ||
                       status.error_code() == grpc::StatusCode::CANCELLED);
    WorkerPool::Outcome outcome = WorkerPool::Outcome::kOk;
    if (!ok) {
      // Implausible first: a cancelled copy (a losing backup) that answered with impossible
      // counts still quarantines its worker.
      outcome = implausible     ? WorkerPool::Outcome::kImplausible
                : call->cancelled ? WorkerPool::Outcome::kCancelled
                : draining      ? WorkerPool::Outcome::kDraining
                : job_unknown   ? WorkerPool::Outcome::kJobUnknown
                : status.error_code() == grpc::StatusCode::UNAVAILABLE
                    ? WorkerPool::Outcome::kUnavailable
                    : WorkerPool::Outcome::kFailed;
    }
    pool_.Record(rpc.worker, outcome, last);

    if (job_ptr != nullptr) {
      Job& job = *job_ptr;
      Task& task = job.tasks[call->task];
      job.copies_in_flight -= std::erase(task.copies, call);
      if (ok && rpc.carried_spec) job.spec_held.insert(rpc.worker->address);
      if (task.state == Task::State::kRunning && ok) {
        ShardCounts counts;
        const v1::ShardResponse& r = response;
        counts.successes.assign(r.successes().begin(), r.successes().end());
        counts.evaluated = r.evaluated();
        counts.rejected = r.rejected();
        // Buffered for the next group commit (StoreShards); the unit cannot complete before it.
        unstored_.push_back(ShardRow{job.stored.id, StoredShard{job.unit_index, job.unit.round,
                                                                task.range, counts,
                                                                rpc.worker->address,
                                                                r.compute_seconds()}});
        task.state = Task::State::kDone;
        job.unit_counts.Add(counts);
        job.unit_perturbations_done += counts.evaluated;
        job.unit_durations.push_back(Seconds(clock_.Now() - rpc.start));
        const double evaluations = static_cast<double>(counts.evaluated) *
                                   static_cast<double>(std::max<std::size_t>(1, job.unit.active.size()));
        if (evaluations > 0 && r.compute_seconds() > 0) {
          const double sample = r.compute_seconds() / evaluations;
          job.seconds_per_evaluation = job.seconds_per_evaluation <= 0
                                           ? sample
                                           : 0.8 * job.seconds_per_evaluation + 0.2 * sample;
        }
        metrics::ShardCompleted(job.unit_durations.back(),
                                counts.evaluated * job.unit.active.size());
        ++job.unit_done;
        if (std::find(job.workers_used.begin(), job.workers_used.end(), rpc.worker->address) ==
            job.workers_used.end()) {
          job.workers_used.push_back(rpc.worker->address);
        }
        if (job.first_k) job.used.push_back(task.range);
        for (Call* other : task.copies) CancelCopy(other, actions);  // the losing backup copy
        if (job.unit_done >= job.needed) {
          for (Task& rest : job.tasks) {  // first-k: the n - k others
            if (rest.state == Task::State::kDone) continue;
            rest.state = Task::State::kDropped;
            for (Call* c : rest.copies) CancelCopy(c, actions);
          }
          job.pending.clear();
          // Every shard of the unit is stored before the unit is reduced.
          const std::string id = job.stored.id;
          StoreShards(actions);
          if (jobs_.contains(id)) CompleteUnit(job, actions);
        } else if (unstored_.size() >= kMaxUnstoredShards) {
          StoreShards(actions);
        }
      } else if (task.state == Task::State::kRunning && job_unknown &&
                 task.spec_resends < options_.max_losses) {
        // Bounded by --max-losses all the same; the next launch of this shard carries the spec
        // (task.spec_next), and so does the next one to that worker.
        ++task.spec_resends;
        task.spec_next = true;
        job.spec_sent.erase(rpc.worker->address);
        // Lost after it held it: once may be a restart or an eviction, twice is a worker that
        // cannot keep the job (--cache-mb 0, a spec larger than its cache, LRU thrashing).
        const std::string& address = rpc.worker->address;
        if (needs_spec_always ||
            (job.spec_held.erase(address) > 0 && !job.spec_lost.insert(address).second)) {
          job.spec_always.insert(address);
        }
        log::Event("coordinator",
                   "shard sent again with the job's spec (not an attempt): " + failure,
                   {{"job", job.stored.id},
                    {"shard", RangeText(task.range)},
                    {"worker", rpc.worker->address}});
        if (task.copies.empty()) {
          task.state = Task::State::kPending;
          task.backed_up = false;
          job.pending.push_front(call->task);
        }
      } else if (task.state == Task::State::kRunning && !call->cancelled) {
        if (job_unknown) {  // resends exhausted: an attempt now, but never name-only again
          task.spec_next = true;
          job.spec_sent.erase(rpc.worker->address);
          job.spec_always.insert(rpc.worker->address);
        }
        task.failed_on.push_back(rpc.worker->address);
        task.last_error = failure;
        const char* kind;
        std::string count;
        if (draining && task.requeues < options_.max_losses) {
          // Handed back by a draining worker: not the shard's fault. Bounded all the same (by
          // --max-losses), so a worker that always claims to drain cannot stall a job forever.
          ++task.requeues;
          kind = "shard requeued (not an attempt)";
        } else if (lost || draining) {
          ++task.losses;
          kind = "shard lost";
          count = std::to_string(task.losses) + "/" + std::to_string(options_.max_losses) +
                  ", not an attempt";
        } else {
          ++task.failures;
          kind = "shard failed";
          count = std::to_string(task.failures) + "/" + std::to_string(options_.max_attempts);
          metrics::ShardFailed();
        }
        log::Event("coordinator",
                   std::string(kind) + (count.empty() ? "" : " (" + count + ")") + ": " + failure,
                   {{"job", job.stored.id},
                    {"shard", RangeText(task.range)},
                    {"worker", rpc.worker->address},
                    {"attempt", std::to_string(task.failures)}});
        const std::string unit_name =
            job.unit.confirmation ? std::string("the confirmation unit")
                                  : "round " + std::to_string(job.unit.round + 1);
        if (status.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
          Fail(job, "worker rejected shard " + RangeText(task.range) + ": " + failure, actions);
        } else if (task.copies.empty()) {
          if (task.failures >= options_.max_attempts) {
            Fail(job,
                 "shard " + RangeText(task.range) + " of " + unit_name + " failed " +
                     std::to_string(task.failures) + " times (--max-attempts " +
                     std::to_string(options_.max_attempts) + "); last error: " + failure,
                 actions);
          } else if (task.losses >= options_.max_losses) {
            Fail(job,
                 "shard " + RangeText(task.range) + " of " + unit_name + " was lost with its " +
                     "worker " + std::to_string(task.losses) + " times (--max-losses " +
                     std::to_string(options_.max_losses) + "); last error: " + failure,
                 actions);
          } else {
            task.state = Task::State::kPending;
            task.backed_up = false;
            task.not_before =
                clock_.Now() + RetryDelay(task.failures + task.losses + task.requeues);
            job.pending.push_front(call->task);
            ++job.retried;
            metrics::ShardRetried();
          }
        }
      }
    }
  }
}

void Scheduler::StoreShards(Actions& actions, OnWriteError on_error) {
  if (unstored_.empty()) return;
  std::vector<ShardRow> rows;
  rows.swap(unstored_);
  const Status s = store_.InsertShards(rows);
  if (s.ok()) return;
  if (on_error == OnWriteError::kDropRows) {
    log::Event("coordinator",
               "database write failed at shutdown: shards dropped, recomputed on restart",
               {{"shards", std::to_string(rows.size())}, {"error", s.message()}});
    return;
  }
  std::vector<std::string> ids;
  for (const ShardRow& row : rows) {
    if (std::find(ids.begin(), ids.end(), row.job) == ids.end()) ids.push_back(row.job);
  }
  for (const std::string& id : ids) {
    auto it = jobs_.find(id);
    if (it != jobs_.end() && it->second->stored.state == v1::JOB_STATE_RUNNING) {
      Fail(*it->second, DatabaseWriteError(s), actions);
    }
  }
  Touch();
}

void Scheduler::CompleteUnit(Job& job, Actions& actions) {
  job.plan.Complete(job.unit_counts);
  ++job.unit_index;
  if (job.plan.done()) {
    Finish(job);
    EndJob(job, actions);
  } else {
    StartUnit(job);
  }
}

void Scheduler::Finish(Job& job) {
  const PlanSummary summary = job.plan.Summarize();
  const double finished = NowUnix();
  v1::PlanResult result = MakePlanResult(*job.resolved, summary, finished - job.stored.started_unix,
                                         job.first_k ? "first-k" : "sync");
  result.set_workers(static_cast<std::uint32_t>(job.workers_used.size()));
  result.set_threads(pool_.ThreadsOf(job.workers_used));
  if (job.first_k) {
    // Units never straddle N: ranges below it are the selection's, the others the held-out
    // confirmation's [N, N + C).
    const std::uint64_t n = job.plan.perturbations_total();
    result.clear_perturbations_used();
    result.clear_confirmation_used();
    const UsedRanges used = SplitUsedRanges(job.used, n);
    for (const IndexRange& r : used.selection) {
      v1::IndexRange* out = result.add_perturbations_used();
      out->set_begin(r.begin);
      out->set_end(r.end);
    }
    for (const IndexRange& r : used.confirmation) {
      v1::IndexRange* out = result.add_confirmation_used();
      out->set_begin(r.begin);
      out->set_end(r.end);
    }
  }
  job.stored.state = v1::JOB_STATE_DONE;
  job.stored.finished_unix = finished;
  job.stored.q_star = result.q_star();
  if (Status s = store_.StoreResult(job.stored.id, result, finished); !s.ok()) {
    RememberUnpersisted(job.stored, result, s);
  }
  log::Event("coordinator", "done",
             {{"job", job.stored.id},
              {"seconds", std::to_string(result.wall_time_seconds())},
              {"q_star", std::to_string(result.q_star())}});
}

void Scheduler::Fail(Job& job, const std::string& error, Actions& actions) {
  log::Event("coordinator", "FAILED: " + error, {{"job", job.stored.id}});
  job.stored.state = v1::JOB_STATE_FAILED;
  job.stored.error = error;
  job.stored.finished_unix = NowUnix();
  if (Status s =
          store_.SetEnded(job.stored.id, v1::JOB_STATE_FAILED, job.stored.finished_unix, error);
      !s.ok()) {
    RememberUnpersisted(job.stored, std::nullopt, s);
  }
  EndJob(job, actions);
}

void Scheduler::RememberUnpersisted(const StoredJob& job, std::optional<v1::PlanResult> result,
                                    const Status& write) {
  log::Event("coordinator",
             DatabaseWriteError(write) + "; its end is kept in memory and written again every second",
             {{"job", job.id}});
  unpersisted_[job.id] = Unpersisted{job, std::move(result)};
}

void Scheduler::RetryUnpersisted() {
  if (unpersisted_.empty() || clock_.Now() < next_persist_retry_) return;
  next_persist_retry_ = clock_.Now() + std::chrono::seconds(1);
  for (auto it = unpersisted_.begin(); it != unpersisted_.end();) {
    const StoredJob& job = it->second.job;
    const Status s = it->second.result
                         ? store_.StoreResult(job.id, *it->second.result, job.finished_unix)
                         : store_.SetEnded(job.id, job.state, job.finished_unix, job.error);
    if (!s.ok()) return;  // still failing: try again in a second
    log::Event("coordinator", "its end is stored now", {{"job", job.id}});
    it = unpersisted_.erase(it);
  }
}

std::optional<v1::PlanResult> Scheduler::UnpersistedResult(const std::string& id) const {
  std::lock_guard lock(mu_);
  auto it = unpersisted_.find(id);
  if (it == unpersisted_.end()) return std::nullopt;
  return it->second.result;
}

void Scheduler::EndJob(Job& job, Actions& actions) {
  for (Task& task : job.tasks) {
    for (Call* c : task.copies) CancelCopy(c, actions);
    task.copies.clear();
  }
  job.copies_in_flight = 0;
  const std::string id = job.stored.id;
  // Its shards not yet stored are of no use any more (it is cancelled or failed; a finished
  // job stored all of its own before its last unit completed).
  std::erase_if(unstored_, [&](const ShardRow& row) { return row.job == id; });
  std::erase(running_, id);
  std::erase(queued_, id);
  if (rr_ >= running_.size()) rr_ = 0;
  jobs_.erase(id);  // `job` is gone from here on
  PromoteQueued();
}

void Scheduler::Kick() {
  Actions actions;
  {
    std::lock_guard lock(mu_);
    PromoteQueued();
    Dispatch(actions);
  }
  Perform(actions);
}

void Scheduler::Run() {
  std::unique_lock lock(mu_);
  while (!stopping_) {
    stop_cv_.wait_for(lock, options_.tick, [this] { return stopping_; });
    lock.unlock();
    Tick();
    lock.lock();
  }
}

void Scheduler::Tick() {
  std::vector<std::shared_ptr<Rpc>> freed;
  Actions actions;
  {
    std::lock_guard lock(mu_);
    freed.swap(finished_rpcs_);
    StoreShards(actions);  // the group commit of what came back since the last tick
    if (!stopping_) Dispatch(actions);
    RetryUnpersisted();
  }
  Perform(actions);
  freed.clear();
}

void Scheduler::Stop() {
  Actions actions;
  {
    std::lock_guard lock(mu_);
    if (stopping_ && !ticker_.joinable()) return;
    stopping_ = true;
    // What came back is kept for the restart; if it cannot be written, the restart recomputes
    // it (the jobs stay RUNNING).
    StoreShards(actions, OnWriteError::kDropRows);
    for (auto& [raw, rpc] : rpcs_) {
      for (Call& call : rpc->calls) call.cancelled = true;
      rpc->cancelled = rpc->calls.size();
      actions.cancel.push_back(rpc);
    }
    changed_.notify_all();
    stop_cv_.notify_all();
  }
  Perform(actions);
  if (ticker_.joinable()) ticker_.join();
  std::unique_lock lock(mu_);
  // Callbacks still arrive for cancelled calls; wait for them so none outlives this object.
  changed_.wait_for(lock, std::chrono::seconds(10), [this] { return rpcs_.empty(); });
}

}  // namespace tolgrasp::coordinator
