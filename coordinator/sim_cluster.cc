#include "coordinator/sim_cluster.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <queue>
#include <utility>

#include "coordinator/admission.h"
#include "coordinator/job_store.h"
#include "core/adaptive_plan.h"

namespace tolgrasp::coordinator {
namespace {

using Steady = std::chrono::steady_clock;

TimeSource::duration FromSeconds(double seconds) {
  return std::chrono::duration_cast<TimeSource::duration>(std::chrono::duration<double>(seconds));
}

double Seconds(TimeSource::duration d) { return std::chrono::duration<double>(d).count(); }

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Seconds `f` takes: wall time, or this thread's CPU time.
double TimeOf(const std::function<void()>& f, bool cpu_time = false) {
  if (cpu_time) {
    const double start = ThreadCpuSeconds();
    f();
    return ThreadCpuSeconds() - start;
  }
  const auto start = Steady::now();
  f();
  return Seconds(Steady::now() - start);
}

// splitmix64 with Box-Muller: the same stream on every platform and standard library (the
// std:: distributions are implementation-defined).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  // Log-normal with median 1.
  double Slowdown(double sigma) { return sigma > 0 ? std::exp(sigma * Normal()) : 1.0; }

 private:
  std::uint64_t state_;
};

// Virtual time: steady time starts at one hour (so no default-constructed time point, which the
// scheduler reads as "no backoff", is ever in the future), system time at a fixed instant.
class SimClock final : public TimeSource {
 public:
  time_point Now() const override { return now_; }
  std::chrono::system_clock::time_point SystemNow() const override {
    return kEpoch + std::chrono::duration_cast<std::chrono::system_clock::duration>(now_ - kStart);
  }
  void AdvanceTo(time_point t) { now_ = std::max(now_, t); }
  double Elapsed() const { return Seconds(now_ - kStart); }

  static constexpr time_point kStart = time_point(std::chrono::hours(1));
  static constexpr std::chrono::system_clock::time_point kEpoch =
      std::chrono::system_clock::time_point(std::chrono::seconds(1'800'000'000));

 private:
  time_point now_ = kStart;
};

// Events in time order; ties in the order they were scheduled (deterministic).
class EventQueue {
 public:
  void At(TimeSource::time_point t, std::function<void()> fn) {
    heap_.push(Event{t, next_seq_++, std::move(fn)});
  }
  bool empty() const { return heap_.empty(); }
  TimeSource::time_point next_time() const { return heap_.top().t; }
  std::function<void()> Pop() {
    std::function<void()> fn = std::move(const_cast<Event&>(heap_.top()).fn);
    heap_.pop();
    return fn;
  }

 private:
  struct Event {
    TimeSource::time_point t;
    std::uint64_t seq;
    std::function<void()> fn;
    bool operator>(const Event& o) const { return t != o.t ? t > o.t : seq > o.seq; }
  };
  std::priority_queue<Event, std::vector<Event>, std::greater<>> heap_;
  std::uint64_t next_seq_ = 0;
};

// The simulated workers behind the transport.
class SimTransport final : public ShardTransport {
 public:
  SimTransport(const SimWorkload& workload, const SimOptions& options, SimClock& clock,
               EventQueue& events, SimJobResult& stats)
      : workload_(workload),
        options_(options),
        clock_(clock),
        events_(events),
        stats_(stats),
        random_(options.seed) {
    for (std::uint32_t i = 0; i < options.nodes; ++i) {
      Node& node = nodes_[NodeAddress(i)];
      node.ready = clock.Now() + FromSeconds(options.startup_seconds +
                                             options.startup_spread_seconds * random_.Uniform());
      node.slowdown = options.node_slowdowns.empty()
                          ? random_.Slowdown(options.node_sigma)
                          : options.node_slowdowns[i % options.node_slowdowns.size()];
      node.thread_free.assign(std::max(1u, options.threads_per_node), TimeSource::time_point{});
    }
  }

  static std::string NodeAddress(std::uint32_t i) { return "sim-node-" + std::to_string(i); }

  void Start(const WorkerPool::Worker& worker, grpc::ClientContext* context,
             const v1::ShardRequest* request, v1::ShardResponse* response,
             std::function<void(grpc::Status)> done) override {
    const IndexRange range{request->range().begin(), request->range().end()};
    StartShards(worker, context, {range}, request->active(),
                [response](std::size_t, const ShardCounts& counts, double compute,
                           const std::string& address) {
                  FillSim(counts, compute, address, response);
                },
                std::move(done));
  }

  // One call of several shards: they arrive together and run one after another on one thread
  // of the node (one slowdown draw and one fault draw for the call), and reply together.
  void StartBatch(const WorkerPool::Worker& worker, grpc::ClientContext* context,
                  const v1::ShardBatchRequest* request, v1::ShardBatchResponse* response,
                  std::function<void(grpc::Status)> done) override {
    std::vector<IndexRange> ranges;
    for (const v1::BatchShard& shard : request->shards()) {
      ranges.push_back({shard.range().begin(), shard.range().end()});
    }
    for (const v1::BatchShard& shard : request->shards()) {
      response->add_results()->set_shard(shard.shard());
    }
    StartShards(worker, context, std::move(ranges), request->active(),
                [response](std::size_t i, const ShardCounts& counts, double compute,
                           const std::string& address) {
                  FillSim(counts, compute, address,
                          response->mutable_results(static_cast<int>(i))->mutable_response());
                  response->set_worker(address);
                },
                std::move(done));
  }

 private:
  using Fill = std::function<void(std::size_t, const ShardCounts&, double, const std::string&)>;

  static void FillSim(const ShardCounts& counts, double compute, const std::string& address,
                      v1::ShardResponse* response) {
    response->mutable_successes()->Assign(counts.successes.begin(), counts.successes.end());
    response->set_evaluated(counts.evaluated);
    response->set_rejected(counts.rejected);
    response->set_compute_seconds(compute);
    response->set_worker(address);
  }

  void StartShards(const WorkerPool::Worker& worker, grpc::ClientContext* context,
                   std::vector<IndexRange> ranges,
                   const google::protobuf::RepeatedField<std::uint32_t>& active_in, Fill fill,
                   std::function<void(grpc::Status)> done) {
    Node& node = nodes_.at(worker.address);
    const TimeSource::time_point now = clock_.Now();
    const TimeSource::time_point deadline = now + std::chrono::duration_cast<TimeSource::duration>(
                                                      context->deadline() - clock_.SystemNow());
    std::vector<std::uint32_t> active(active_in.begin(), active_in.end());
    if (active.empty()) {
      active.resize(workload_.candidates());
      std::iota(active.begin(), active.end(), std::uint32_t{0});
    }
    ++stats_.calls;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> keys;
    for (const IndexRange& range : ranges) {
      keys.emplace_back(range.begin, range.end);
      if (running_[keys.back()]++ > 0) ++stats_.backups;
    }

    // Arrival, then the earliest free thread of the node once it has started.
    const TimeSource::time_point arrival = now + FromSeconds(OneWay());
    auto thread = std::min_element(node.thread_free.begin(), node.thread_free.end());
    const TimeSource::time_point begin = std::max({arrival, node.ready, *thread});
    const double slowdown = node.slowdown * random_.Slowdown(options_.shard_sigma);
    std::vector<double> shard_compute;
    double compute = 0;
    for (const IndexRange& range : ranges) {
      shard_compute.push_back(workload_.ComputeSeconds(range, active.size()) * slowdown);
      compute += shard_compute.back();
    }
    if (options_.resolve_on_first_call && !node.resolved) {
      node.resolved = true;
      compute += workload_.resolve_seconds();
      shard_compute.front() += workload_.resolve_seconds();
    }
    const TimeSource::time_point finish = begin + FromSeconds(compute);
    *thread = finish;
    const double overhead =
        options_.overhead_seconds.empty()
            ? 0.0
            : options_.overhead_seconds[random_.Next() % options_.overhead_seconds.size()];
    const TimeSource::time_point reply = finish + FromSeconds(OneWay() + overhead);
    const bool fault = options_.fault_rate > 0 && random_.Uniform() < options_.fault_rate;

    auto call = std::make_shared<Pending>();
    call->done = std::move(done);
    call->keys = std::move(keys);
    call->thread = &*thread;
    call->begin = begin;
    call->finish = finish;
    calls_[context] = call;
    if (reply > deadline) {
      events_.At(deadline, [this, context, call] {
        ++stats_.deadline_exceeded;
        Deliver(context, call,
                grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "Deadline Exceeded"));
      });
      return;
    }
    events_.At(reply, [this, context, call, fill = std::move(fill), ranges = std::move(ranges),
                       active = std::move(active), shard_compute = std::move(shard_compute),
                       fault, address = worker.address] {
      if (call->delivered) return;
      if (fault) {
        ++stats_.faults;
        Deliver(context, call, grpc::Status(grpc::StatusCode::INTERNAL, "simulated fault"));
        return;
      }
      for (std::size_t i = 0; i < ranges.size(); ++i) {
        fill(i, workload_.Counts(ranges[i], active), shard_compute[i], address);
      }
      Deliver(context, call, grpc::Status::OK);
    });
  }

 public:

  void Cancel(grpc::ClientContext* context) override {
    auto it = calls_.find(context);
    if (it == calls_.end()) return;  // already delivered
    std::shared_ptr<Pending> call = it->second;
    if (call->cancel_requested) return;
    call->cancel_requested = true;
    // gRPC runs the callback of a cancelled call soon, never inside TryCancel: the next event.
    events_.At(clock_.Now(), [this, context, call] {
      if (call->delivered) return;
      ++stats_.cancelled;
      // The worker stops within one perturbation: its thread is free now (or, for a call that
      // had not begun, when it would have begun).
      if (*call->thread == call->finish) *call->thread = std::max(clock_.Now(), call->begin);
      Deliver(context, call, grpc::Status(grpc::StatusCode::CANCELLED, "Cancelled"));
    });
  }

  std::size_t in_flight() const { return calls_.size(); }
  std::size_t shards_in_flight() const {
    std::size_t n = 0;
    for (const auto& [context, call] : calls_) n += call->keys.size();
    return n;
  }

 private:
  struct Node {
    TimeSource::time_point ready;
    double slowdown = 1;
    bool resolved = false;
    std::vector<TimeSource::time_point> thread_free;
  };
  struct Pending {
    std::function<void(grpc::Status)> done;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> keys;  // the ranges it carries
    TimeSource::time_point* thread =
        nullptr;                           // its node's thread (stable: nodes are never resized)
    TimeSource::time_point begin, finish;  // of its compute there
    bool delivered = false, cancel_requested = false;
  };

  double OneWay() {
    if (options_.jitter_seconds <= 0) return options_.latency_seconds;
    return std::max(0.0, options_.latency_seconds + options_.jitter_seconds * random_.Normal());
  }

  void Deliver(grpc::ClientContext* context, const std::shared_ptr<Pending>& call,
               grpc::Status status) {
    if (call->delivered) return;
    call->delivered = true;
    calls_.erase(context);
    for (const auto& key : call->keys) --running_[key];
    auto done = std::move(call->done);
    done(std::move(status));
  }

  const SimWorkload& workload_;
  const SimOptions& options_;
  SimClock& clock_;
  EventQueue& events_;
  SimJobResult& stats_;
  Random random_;
  std::map<std::string, Node> nodes_;
  std::map<grpc::ClientContext*, std::shared_ptr<Pending>> calls_;
  std::map<std::pair<std::uint64_t, std::uint64_t>, int> running_;  // copies per range
};

Status CheckOptions(const SimOptions& o) {
  const auto bad = [](const std::string& field, double value, const std::string& want) {
    return Status::InvalidArgument(field + ": " + want + ", got " + std::to_string(value));
  };
  if (o.nodes < 1 || o.nodes > 100'000) return bad("nodes", o.nodes, "must be in [1, 100000]");
  if (o.threads_per_node < 1) return bad("threads_per_node", 0, "must be >= 1");
  if (o.worker_slots < 1) return bad("worker_slots", 0, "must be >= 1");
  const std::pair<const char*, double> non_negative[] = {
      {"latency_seconds", o.latency_seconds}, {"jitter_seconds", o.jitter_seconds},
      {"node_sigma", o.node_sigma},           {"shard_sigma", o.shard_sigma},
      {"startup_seconds", o.startup_seconds}, {"startup_spread_seconds", o.startup_spread_seconds}};
  for (const auto& [field, value] : non_negative) {
    if (!(value >= 0) || !std::isfinite(value)) return bad(field, value, "must be finite and >= 0");
  }
  if (!(o.fault_rate >= 0 && o.fault_rate < 1)) {
    return bad("fault_rate", o.fault_rate, "must be in [0, 1)");
  }
  for (double v : o.node_slowdowns) {
    if (!(v > 0) || !std::isfinite(v)) return bad("node_slowdowns", v, "must be finite and > 0");
  }
  for (double v : o.overhead_seconds) {
    if (!(v >= 0) || !std::isfinite(v))
      return bad("overhead_seconds", v, "must be finite and >= 0");
  }
  return Status::Ok();
}

}  // namespace

Result<SimWorkload> SimWorkload::Measure(const ResolvedJob& job, std::uint64_t indices,
                                         std::uint64_t setup_sample, bool cpu_time) {
  SimWorkload w;
  w.candidates_ = job.model.candidates.size();
  std::vector<std::uint32_t> all(w.candidates_);
  std::iota(all.begin(), all.end(), std::uint32_t{0});
  w.seconds_.resize(indices);
  w.rejected_.resize(indices);
  w.success_bits_.assign((indices * w.candidates_ + 63) / 64, 0);
  for (std::uint64_t k = 0; k < indices; ++k) {
    Result<ShardCounts> counts = Status::Internal("not run");
    w.seconds_[k] = TimeOf(
        [&] {
          counts = EvaluateShard(job.model, IndexRange{k, k + 1}, all, 1);
        },
        cpu_time);
    if (!counts.ok()) return counts.status();
    w.rejected_[k] = counts->rejected > 0;
    for (std::size_t c = 0; c < w.candidates_; ++c) {
      if (counts->successes[c] > 0) {
        const std::uint64_t bit = k * w.candidates_ + c;
        w.success_bits_[bit / 64] |= std::uint64_t{1} << (bit % 64);
      }
    }
  }
  // A preemption (this machine is shared) shows as one index many times slower than its
  // neighbours; the perturbation's own cost does not change when it is run again. So every
  // index slower than 4 x the median is timed up to three more times and the fastest kept.
  if (indices > 0) {
    std::vector<double> sorted = w.seconds_;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(indices / 2),
                     sorted.end());
    const double slow = 4 * sorted[indices / 2];
    for (std::uint64_t k = 0; k < indices; ++k) {
      for (int again = 0; again < 3 && w.seconds_[k] > slow; ++again) {
        w.seconds_[k] = std::min(w.seconds_[k],
                                 TimeOf(
                                     [&] {
                                       (void)EvaluateShard(job.model, IndexRange{k, k + 1}, all, 1);
                                     },
                                     cpu_time));
      }
    }
  }
  const std::uint64_t sample = std::min(setup_sample, indices);
  if (sample >= 2) {
    // The best of three: a preemption only ever adds time.
    Status status = Status::Ok();
    double one_call = 1e300;
    for (int i = 0; i < 3 && status.ok(); ++i) {
      one_call = std::min(one_call, TimeOf(
                                        [&] {
                                          Result<ShardCounts> counts = EvaluateShard(
                                              job.model, IndexRange{0, sample}, all, 1);
                                          if (!counts.ok()) status = counts.status();
                                        },
                                        cpu_time));
    }
    if (!status.ok()) return status;
    const double singles = std::accumulate(
        w.seconds_.begin(), w.seconds_.begin() + static_cast<std::ptrdiff_t>(sample), 0.0);
    w.setup_ = std::max(0.0, (singles - one_call) / static_cast<double>(sample - 1));
    for (double& s : w.seconds_) s = std::max(0.0, s - w.setup_);
  }
  // The worker resolves a job once (its cache): the best of three, as the cost without noise.
  w.resolve_ = 1e300;
  for (int i = 0; i < 3; ++i) {
    Status status = Status::Ok();
    w.resolve_ = std::min(w.resolve_, TimeOf(
                                          [&] {
                                            Result<ResolvedJob> again = ResolveJob(job.spec);
                                            if (!again.ok()) status = again.status();
                                          },
                                          cpu_time));
    if (!status.ok()) return status;
  }
  return w;
}

SimWorkload SimWorkload::WithUniformCost(double seconds) const {
  SimWorkload w = *this;
  std::fill(w.seconds_.begin(), w.seconds_.end(), seconds);
  w.setup_ = 0;
  w.resolve_ = 0;
  return w;
}

SimWorkload SimWorkload::Scaled(double factor) const {
  SimWorkload w = *this;
  for (double& s : w.seconds_) s *= factor;
  return w;
}

double SimWorkload::ComputeSeconds(IndexRange range, std::size_t active) const {
  double sum = 0;
  for (std::uint64_t k = range.begin; k < range.end && k < seconds_.size(); ++k) sum += seconds_[k];
  const double fraction =
      candidates_ == 0 ? 1.0 : static_cast<double>(active) / static_cast<double>(candidates_);
  return setup_ + sum * fraction;
}

ShardCounts SimWorkload::Counts(IndexRange range, std::span<const std::uint32_t> active) const {
  ShardCounts counts;
  counts.successes.assign(active.size(), 0);
  for (std::uint64_t k = range.begin; k < range.end; ++k) {
    ++counts.evaluated;
    if (rejected_[k]) {
      ++counts.rejected;
      continue;
    }
    for (std::size_t i = 0; i < active.size(); ++i) {
      const std::uint64_t bit = k * candidates_ + active[i];
      counts.successes[i] += (success_bits_[bit / 64] >> (bit % 64)) & 1u;
    }
  }
  return counts;
}

SimCluster::SimCluster(const SimWorkload& workload, SimOptions options)
    : workload_(workload), options_(std::move(options)) {}

SimCluster::~SimCluster() = default;

Result<SimJobResult> SimCluster::Run(const v1::SubmitRequest& request) {
  if (Status s = CheckOptions(options_); !s.ok()) return s;
  Result<ResolvedJob> resolved = ResolveJob(request.job(), options_.scheduler.limits);
  if (!resolved.ok()) return resolved.status();
  // The service's own check (admission.h), with its default --max-shards.
  if (grpc::Status s = CheckCollection(request, resolved->schedule, AdmissionLimits{}.max_shards);
      !s.ok()) {
    return Status::InvalidArgument(s.error_message());
  }
  if (grpc::Status s = CheckShardCounts(request, resolved->schedule, AdmissionLimits{}); !s.ok()) {
    return Status::InvalidArgument(s.error_message());
  }
  const std::uint64_t end = PerturbationIndexEnd(resolved->schedule);
  if (end > workload_.indices() || resolved->model.candidates.size() != workload_.candidates()) {
    return Status::InvalidArgument("workload: measured " + std::to_string(workload_.indices()) +
                                   " indices of " + std::to_string(workload_.candidates()) +
                                   " candidates, the job needs " + std::to_string(end) + " of " +
                                   std::to_string(resolved->model.candidates.size()));
  }

  SimJobResult stats;
  SimClock clock;
  EventQueue events;
  WorkerPoolOptions pool_options;
  pool_options.slots_override = options_.worker_slots;
  WorkerPool pool(pool_options, nullptr);
  for (std::uint32_t i = 0; i < options_.nodes; ++i) {
    pool.AddStatic(SimTransport::NodeAddress(i), options_.threads_per_node);
  }
  Result<std::unique_ptr<JobStore>> store = JobStore::Open(":memory:");
  if (!store.ok()) return store.status();
  // Each run its own stream: a repeat draws new slowdowns, the same seed replays all runs.
  SimOptions run_options = options_;
  run_options.seed = options_.seed + 0x632be59bd9b4e019ULL * ++runs_;
  SimTransport transport(workload_, run_options, clock, events, stats);
  const std::string id = "sim-" + std::to_string(runs_);
  {
    Scheduler scheduler(pool, *store.value(), options_.scheduler, transport, clock);
    StoredJob job;
    job.id = id;
    job.request = request;
    job.state = v1::JOB_STATE_QUEUED;
    job.submitted_unix =
        std::chrono::duration<double>(clock.SystemNow().time_since_epoch()).count();
    job.part_name = request.job().part().name();
    job.mode = request.mode() == v1::COLLECTION_MODE_FIRST_K ? "first-k" : "sync";
    job.client = "simulation";
    if (Status s = store.value()->InsertJob(job); !s.ok()) return s;
    Scheduler::Reservation slot = scheduler.Reserve(1);
    scheduler.Add(job, std::make_shared<const ResolvedJob>(std::move(resolved).value()),
                  std::move(slot));

    const auto active = [&] { return scheduler.ActiveJobs() > 0 || transport.in_flight() > 0; };
    std::function<void()> tick = [&] {
      scheduler.Tick();
      if (active()) events.At(clock.Now() + options_.scheduler.tick, tick);
    };
    events.At(clock.Now() + options_.scheduler.tick, tick);
    const double limit = 10.0 *
                         std::chrono::duration<double>(options_.scheduler.rpc_timeout).count() *
                         static_cast<double>(request.job().perturbations_per_round_size() + 2);
    while (!events.empty() && active()) {
      clock.AdvanceTo(events.next_time());
      if (clock.Elapsed() > limit) {
        scheduler.Cancel(id);
        // Deliver the cancellations (immediate events), so no call outlives the scheduler.
        while (!events.empty() && transport.in_flight() > 0) {
          clock.AdvanceTo(events.next_time());
          events.Pop()();
        }
        return Status::Internal("simulation: job " + id + " did not end within " +
                                std::to_string(limit) + " simulated seconds");
      }
      events.Pop()();
      ++stats.events;
      // Every copy Progress counts is a shard of a call still in flight (those of an earlier
      // unit, and cancelled ones not yet answered, are in flight but no longer counted).
      if (const std::optional<v1::ProgressEvent> p = scheduler.Progress(id)) {
        if (p->shards_in_flight() > transport.shards_in_flight()) ++stats.progress_miscounts;
        stats.progress_max_in_flight = std::max(stats.progress_max_in_flight, p->shards_in_flight());
      }
    }
    scheduler.Tick();  // frees the last finished calls
  }

  Result<std::optional<StoredJob>> ended = store.value()->LoadJob(id);
  if (!ended.ok()) return ended.status();
  if (!ended.value()) return Status::Internal("simulation: job " + id + " not in the store");
  const StoredJob& job = *ended.value();
  stats.state = job.state;
  stats.error = job.error;
  stats.wall_seconds = job.finished_unix - job.started_unix;
  if (job.state == v1::JOB_STATE_DONE) {
    Result<std::optional<v1::PlanResult>> result = store.value()->LoadResult(id);
    if (!result.ok()) return result.status();
    if (result.value()) stats.result = *result.value();
  }
  Result<std::vector<StoredShard>> shards = store.value()->LoadShards(id);
  if (!shards.ok()) return shards.status();
  std::map<std::string, double> per_node;
  for (const StoredShard& s : shards.value()) per_node[s.worker] += s.compute_seconds;
  for (const auto& [node, seconds] : per_node) {
    stats.compute_mean_seconds += seconds;
    stats.compute_max_seconds = std::max(stats.compute_max_seconds, seconds);
  }
  stats.nodes_used = static_cast<std::uint32_t>(per_node.size());
  if (!per_node.empty()) stats.compute_mean_seconds /= static_cast<double>(per_node.size());
  return stats;
}

std::span<const TableIIRow> PaperTableII() {
  // Transcribed from the paper's Table II: {nodes, MATLAB mean[3], MATLAB sd[3], PiCloud
  // mean[3], PiCloud sd[3]} for configurations 1, 2, 3.
  static constexpr TableIIRow kRows[] = {
      {10, {72.6, 944.2, 1023.9}, {3.7, 66.5, 96.1}, {139.4, 1022.2, 1109.1}, {9.2, 75.1, 106.6}},
      {25, {29.5, 407.8, 140.1}, {5.4, 60.5, 19.7}, {98.1, 496.3, 197.7}, {21.7, 77.9, 26.6}},
      {50, {14.2, 208.9, 218.3}, {2.1, 38.1, 30.1}, {74.8, 291.5, 289.3}, {18.0, 56.6, 39.5}},
      {100, {8.0, 107.2, 106.2}, {1.5, 15.6, 17.7}, {71.3, 195.2, 182.3}, {18.7, 30.5, 29.8}},
      {250, {4.1, 44.1, 42.8}, {0.8, 5.7, 6.7}, {62.8, 135.3, 118.2}, {12.8, 18.9, 18.7}},
      {500, {2.6, 20.0, 18.8}, {0.5, 3.8, 6.2}, {60.3, 105.7, 90.9}, {11.5, 20.9, 19.9}},
  };
  return kRows;
}

StragglerFit FitTableII() {
  // Linear least squares of y = a + b x with y = cv^2, x = 1 / m, m = 500 / n.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int count = 0;
  for (const TableIIRow& row : PaperTableII()) {
    for (int c = 0; c < 3; ++c) {
      const double cv = row.matlab_sd[c] / row.matlab_mean[c];
      const double x = static_cast<double>(row.nodes) / 500.0, y = cv * cv;
      sx += x, sy += y, sxx += x * x, sxy += x * y;
      ++count;
    }
  }
  StragglerFit fit;
  const double n = count;
  fit.perturbation_var = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  fit.node_var = (sy - fit.perturbation_var * sx) / n;
  fit.node_sigma = std::sqrt(std::log1p(std::max(0.0, fit.node_var)));
  double sq = 0;
  for (const TableIIRow& row : PaperTableII()) {
    for (int c = 0; c < 3; ++c) {
      const double cv = row.matlab_sd[c] / row.matlab_mean[c];
      const double fitted =
          std::sqrt(std::max(0.0, fit.node_var + fit.perturbation_var * row.nodes / 500.0));
      sq += (fitted - cv) * (fitted - cv);
    }
  }
  fit.rms_cv_error = std::sqrt(sq / n);
  return fit;
}

}  // namespace tolgrasp::coordinator
