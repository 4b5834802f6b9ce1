#include "worker/worker_service.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <system_error>
#include <thread>

#include "proto/drain.h"
#include "proto/grpc_server.h"
#include "proto/job_digest.h"
#include "proto/log.h"

namespace tolgrasp::worker {
namespace {

// How often a running shard's call is checked for cancellation. A shard stops within this
// plus one perturbation (typically well under a millisecond); 2 ms keeps the watcher's cost
// negligible while making first-k's cancellations prompt.
constexpr std::chrono::milliseconds kCancelPollPeriod{2};

std::string Hostname() {
  char name[256] = {};
  if (gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

// RAII: counts a call in flight for its duration.
class InFlight {
 public:
  explicit InFlight(std::atomic<std::uint64_t>& counter) : counter_(counter) { ++counter_; }
  ~InFlight() { --counter_; }
  InFlight(const InFlight&) = delete;
  InFlight& operator=(const InFlight&) = delete;

 private:
  std::atomic<std::uint64_t>& counter_;
};

std::string PrefixField(std::string_view prefix, const std::string& message) {
  return std::string(prefix) + message;
}

}  // namespace

WorkerService::WorkerService(WorkerOptions options)
    : options_(std::move(options)), cache_(options_.cache_bytes), watcher_(kCancelPollPeriod) {}

Result<std::shared_ptr<const CachedJob>> WorkerService::Resolve(const v1::JobSpec& spec,
                                                              const Candidates& candidates_in) {
  Result<ResolvedJob> resolved = ResolveJob(spec, options_.limits);
  if (!resolved.ok()) {
    const Status& s = resolved.status();
    return s.code() == Status::Code::kResourceExhausted
               ? Status::ResourceExhausted(PrefixField("job.", s.message()))
               : Status::InvalidArgument(PrefixField("job.", s.message()));
  }
  // N, or N + C when the plan may end with the confirmation unit on [N, N + C).
  const std::uint64_t index_end = PerturbationIndexEnd(resolved.value().schedule);
  auto job = std::make_shared<CachedJob>(
      CachedJob{std::move(resolved.value().model), index_end, 0});
  if (candidates_in.size() > 0) {
    std::vector<Grasp> candidates;
    candidates.reserve(static_cast<std::size_t>(candidates_in.size()));
    for (int i = 0; i < candidates_in.size(); ++i) {
      const std::string field = "candidates[" + std::to_string(i) + "]";
      Result<Grasp> grasp = FromProto(candidates_in.Get(i), field);
      if (!grasp.ok()) return grasp.status();
      candidates.push_back(grasp.value());
    }
    job->model.candidates = std::move(candidates);
  }
  job->bytes = EstimateBytes(job->model);
  return std::shared_ptr<const CachedJob>(std::move(job));
}

grpc::Status WorkerService::FindJob(const std::string& job_hash, const v1::JobSpec* spec,
                                    const Candidates& candidates,
                                    std::shared_ptr<const CachedJob>* job) {
  const auto resolve = [&] { return Resolve(*spec, candidates); };
  Result<std::shared_ptr<const CachedJob>> found = Status::Internal("unset");
  if (!job_hash.empty()) {
    const std::string& name = job_hash;
    if (name.size() != kJobDigestBytes) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "job_hash: must be the job's SHA-256 (32 bytes), got " +
                  std::to_string(name.size()) + " bytes"};
    }
    if (candidates.size() > 0) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "candidates: not allowed with job_hash (give explicit grasps in job.grasps)"};
    }
    if (spec == nullptr) {
      *job = cache_.Find(name);
      if (*job == nullptr) {
        return {grpc::StatusCode::FAILED_PRECONDITION, "job unknown: " + DigestHex(name)};
      }
      return grpc::Status::OK;
    }
    // Marked "resolving" under the claimed name first, so the name-only shards the coordinator
    // sends with it (one per slot at a job's start) wait for this spec instead of answering
    // "job unknown"; hashed inside the resolver, never taken on trust: a name enters the cache
    // only with its own spec.
    bool mismatch = false;
    std::string own;
    found = cache_.Get(name, [&]() -> Result<std::shared_ptr<const CachedJob>> {
      own = JobDigest(*spec);
      if (own != name) {
        mismatch = true;
        return Status::InvalidArgument("job_hash: not the SHA-256 of the job sent");
      }
      return resolve();
    });
    if (mismatch) {
      // The sender's bytes hash to the name, ours of the re-serialized spec do not: protobuf
      // writes the fields it does not know last, so a coordinator that knows a JobSpec field
      // this worker does not (a rolling upgrade) names the job differently. The spec is
      // authoritative for this call: evaluated from it, cached under no name (not the claimed
      // one, which it may not be; not our own, which the coordinator never sends).
      log::Event("worker",
                 "job_hash is not the SHA-256 of the job as this worker serializes it: shard "
                 "evaluated from the spec sent, nothing cached",
                 {{"job_hash", DigestHex(name)}, {"own_hash", DigestHex(own)}});
      found = resolve();
    }
  } else {
    // The older protocol: the whole job on every shard. Cached under the same names.
    if (spec == nullptr) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "job: missing (a shard carries its whole job, or names it by job_hash)"};
    }
    found = cache_.Get(candidates.size() > 0 ? JobWithCandidatesDigest(*spec, candidates)
                                             : JobDigest(*spec),
                       resolve);
  }
  if (!found.ok()) return ToGrpcStatus(found.status());
  *job = std::move(found).value();
  return grpc::Status::OK;
}

namespace {

// The worker's own limit on a request's list (`candidates`, `active`): before anything is
// built or cached, so a client-supplied list is as bounded as a generated one.
grpc::Status CheckListLimit(const char* field, int size, std::size_t max_candidates) {
  if (static_cast<std::size_t>(size) <= max_candidates) return grpc::Status::OK;
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          std::string(field) + ": " + std::to_string(size) +
              " entries exceed the limit max_candidates = " + std::to_string(max_candidates) +
              " (worker --max-candidates)"};
}

// `field`: a non-empty [begin, end) within the job's indices.
grpc::Status CheckRange(const std::string& field, const v1::IndexRange& r,
                        std::uint64_t perturbations_total) {
  if (r.begin() >= r.end()) {
    return {grpc::StatusCode::INVALID_ARGUMENT, field + ": must be non-empty [begin, end), got [" +
                                                    std::to_string(r.begin()) + ", " +
                                                    std::to_string(r.end()) + ")"};
  }
  if (r.end() > perturbations_total) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            field + ".end: " + std::to_string(r.end()) + " exceeds the job's " +
                std::to_string(perturbations_total) + " perturbation indices (N + confirmation)"};
  }
  return grpc::Status::OK;
}

// The active list (empty: every candidate), checked: in range and strictly ascending.
grpc::Status ActiveList(const google::protobuf::RepeatedField<std::uint32_t>& in,
                        std::size_t num_candidates, std::vector<std::uint32_t>* active) {
  active->assign(in.begin(), in.end());
  if (active->empty()) {
    active->resize(num_candidates);
    std::iota(active->begin(), active->end(), std::uint32_t{0});
  }
  for (std::size_t i = 0; i < active->size(); ++i) {
    const std::uint32_t a = (*active)[i];
    if (a >= num_candidates) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "active[" + std::to_string(i) + "]: candidate " + std::to_string(a) +
                  " out of range (the job has " + std::to_string(num_candidates) + " candidates)"};
    }
    if (i > 0 && a <= (*active)[i - 1]) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "active[" + std::to_string(i) + "]: must be strictly ascending, got " +
                  std::to_string(a) + " after " + std::to_string((*active)[i - 1])};
    }
  }
  return grpc::Status::OK;
}

void FillResponse(const ShardCounts& counts, double seconds, const std::string& worker,
                  v1::ShardResponse* response) {
  response->mutable_successes()->Assign(counts.successes.begin(), counts.successes.end());
  response->set_evaluated(counts.evaluated);
  response->set_rejected(counts.rejected);
  response->set_compute_seconds(seconds);
  response->set_worker(worker);
}

}  // namespace

int WorkerService::ThreadsForCall(std::uint32_t requested) const {
  // The worker's pool is shared by its concurrent calls (the coordinator sends up to `threads`
  // at once, each then runs on one); a lone call gets all of them.
  if (requested > 0) return std::min(options_.threads, static_cast<int>(requested));
  const int concurrent = static_cast<int>(std::max<std::uint64_t>(1, in_flight_.load()));
  return std::max(1, options_.threads / concurrent);
}

grpc::Status WorkerService::EvaluateShard(grpc::ServerContext* context,
                                          const v1::ShardRequest* request,
                                          v1::ShardResponse* response) {
  InFlight in_flight(in_flight_);
  const auto start = std::chrono::steady_clock::now();
  if (draining_.load()) return DrainingStatus("shutting down, shard not started");
  for (const auto& [field, size] :
       {std::pair<const char*, int>{"candidates", request->candidates_size()},
        std::pair<const char*, int>{"active", request->active_size()}}) {
    if (grpc::Status s = CheckListLimit(field, size, options_.limits.max_candidates); !s.ok()) {
      return s;
    }
  }
  std::shared_ptr<const CachedJob> cached;
  if (grpc::Status s = FindJob(request->job_hash(), request->has_job() ? &request->job() : nullptr,
                               request->candidates(), &cached);
      !s.ok()) {
    return s;
  }
  const CachedJob& job = *cached;

  const v1::IndexRange& r = request->range();
  if (grpc::Status s = CheckRange("range", r, job.perturbations_total); !s.ok()) return s;
  std::vector<std::uint32_t> active;
  if (grpc::Status s = ActiveList(request->active(), job.model.candidates.size(), &active);
      !s.ok()) {
    return s;
  }
  const int threads = ThreadsForCall(request->threads());

  std::atomic<bool> cancel{false};
  const std::uint64_t watch_id = watcher_.Register(context, &cancel);
  Result<ShardCounts> counts =
      tolgrasp::EvaluateShard(job.model, IndexRange{r.begin(), r.end()}, active, threads, &cancel);
  watcher_.Unregister(watch_id);
  if (cancel.load() || context->IsCancelled()) {
    ++cancelled_;
    // Stopped by the drain, not by the caller: hand it back, it did nothing wrong.
    if (draining_.load() && !context->IsCancelled()) {
      return DrainingStatus("shutting down, shard stopped");
    }
    return {grpc::StatusCode::CANCELLED, "shard cancelled"};
  }
  if (!counts.ok()) return ToGrpcStatus(counts.status());

  FillResponse(*counts, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
               options_.name, response);
  ++served_;
  return grpc::Status::OK;
}

grpc::Status WorkerService::EvaluateShards(grpc::ServerContext* context,
                                           const v1::ShardBatchRequest* request,
                                           v1::ShardBatchResponse* response) {
  InFlight in_flight(in_flight_);
  if (draining_.load()) return DrainingStatus("shutting down, shards not started");
  const int count = request->shards_size();
  if (count == 0) {
    return {grpc::StatusCode::INVALID_ARGUMENT, "shards: must not be empty"};
  }
  if (static_cast<std::uint32_t>(count) > options_.max_batch_shards) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "shards: " + std::to_string(count) + " shards exceed the limit max_batch_shards = " +
                std::to_string(options_.max_batch_shards) + " (worker --max-batch-shards)"};
  }
  if (request->job_hash().empty()) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "job_hash: required (a batch names its job; the spec may go with it)"};
  }
  if (grpc::Status s =
          CheckListLimit("active", request->active_size(), options_.limits.max_candidates);
      !s.ok()) {
    return s;
  }
  std::shared_ptr<const CachedJob> cached;
  if (grpc::Status s = FindJob(request->job_hash(), request->has_job() ? &request->job() : nullptr,
                               Candidates(), &cached);
      !s.ok()) {
    return s;
  }
  const CachedJob& job = *cached;
  std::vector<std::uint32_t> active;
  if (grpc::Status s = ActiveList(request->active(), job.model.candidates.size(), &active);
      !s.ok()) {
    return s;
  }
  // The answer must fit the send limit: a count per active candidate per shard, each at most
  // its range's size (a varint), plus each result's framing. Refused before any compute, so the
  // coordinator can split the call at once (docs/operations.md "Several shards per call").
  {
    const std::size_t candidates = std::max<std::size_t>(1, active.size());
    std::uint64_t bytes = 64;  // the response's own fields (worker name)
    std::uint64_t widest = 0;
    for (const v1::BatchShard& shard : request->shards()) {
      const std::uint64_t size =
          shard.range().end() > shard.range().begin() ? shard.range().end() - shard.range().begin()
                                                      : 0;
      widest = std::max(widest, size);
      std::uint64_t count_bytes = 1;
      for (std::uint64_t v = size; v >= 0x80; v >>= 7) ++count_bytes;
      bytes += 64 + count_bytes * candidates;
    }
    if (bytes > options_.max_message_bytes) {
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              "shards: " + std::to_string(count) + " x " + std::to_string(candidates) +
                  " active candidates (ranges up to " + std::to_string(widest) +
                  " perturbations) need up to " + std::to_string(bytes) +
                  " bytes of answer, which exceed --max-message-mb " +
                  std::to_string(options_.max_message_bytes >> 20) + " (" +
                  std::to_string(options_.max_message_bytes) + " bytes)"};
    }
  }

  // Lanes: each takes the next shard not yet started and runs it on threads / lanes threads,
  // so a batch of many small shards keeps every thread of its share busy and a batch of a few
  // large ones still uses them all. Results do not depend on the lanes (core's counts do not
  // depend on threads).
  const int threads = ThreadsForCall(request->threads());
  const int lanes = std::min(threads, count);
  const int threads_per_shard = std::max(1, threads / lanes);
  for (int i = 0; i < count; ++i) {
    v1::ShardResult* result = response->add_results();
    result->set_shard(request->shards(i).shard());
  }
  std::atomic<bool> cancel{false};
  std::atomic<int> next{0};
  // Counted for this call only, and added to the worker's counters once its answer is known:
  // a cancelled call returns none of its shards, so none of them counts as served.
  std::atomic<std::uint64_t> done{0};     // shards computed, in the answer if it goes out
  std::atomic<std::uint64_t> stopped{0};  // shards stopped or not started by a drain
  const std::uint64_t watch_id = watcher_.Register(context, &cancel);
  const auto lane = [&] {
    for (;;) {
      const int i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= count) return;
      v1::ShardResult& result = *response->mutable_results(i);
      const v1::IndexRange& r = request->shards(i).range();
      if (grpc::Status s = CheckRange("shards[" + std::to_string(i) + "].range", r,
                                      job.perturbations_total);
          !s.ok()) {
        result.set_code(static_cast<int>(s.error_code()));
        result.set_message(s.error_message());
        continue;
      }
      if (cancel.load()) {  // a drain (a cancelled call's results are not read)
        stopped.fetch_add(1, std::memory_order_relaxed);
        const grpc::Status s = DrainingStatus("shutting down, shard not started");
        result.set_code(static_cast<int>(s.error_code()));
        result.set_message(s.error_message());
        continue;
      }
      const auto start = std::chrono::steady_clock::now();
      Result<ShardCounts> counts = tolgrasp::EvaluateShard(
          job.model, IndexRange{r.begin(), r.end()}, active, threads_per_shard, &cancel);
      if (counts.ok()) {  // complete even if the cancel flag rose just after
        FillResponse(*counts,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                     std::string(), result.mutable_response());  // the worker: once, below
        done.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (cancel.load()) stopped.fetch_add(1, std::memory_order_relaxed);
      const grpc::Status s = cancel.load() ? DrainingStatus("shutting down, shard stopped")
                                           : ToGrpcStatus(counts.status());
      result.set_code(static_cast<int>(s.error_code()));
      result.set_message(s.error_message());
    }
  };
  if (lanes <= 1) {
    lane();
  } else {
    std::vector<std::thread> helpers;
    helpers.reserve(static_cast<std::size_t>(lanes - 1));
    for (int t = 1; t < lanes; ++t) {
      // A thread that cannot start (std::system_error: out of threads) is not fatal: the call
      // runs on the lanes that did start (at least this one), with the same results.
      try {
        helpers.emplace_back(lane);
      } catch (const std::system_error&) {
        break;
      }
    }
    lane();
    for (std::thread& helper : helpers) helper.join();
  }
  watcher_.Unregister(watch_id);
  if (context->IsCancelled() || (cancel.load() && !draining_.load())) {
    // None of its shards is returned: each counts as cancelled, none as served.
    cancelled_ += static_cast<std::uint64_t>(count);
    return {grpc::StatusCode::CANCELLED, "shards cancelled"};
  }
  // Drained: the shards it stopped say so and count as cancelled; the others are answered.
  cancelled_ += stopped.load();
  served_ += done.load();
  response->set_worker(options_.name);
  ++batches_;
  return grpc::Status::OK;
}

grpc::Status WorkerService::Info(grpc::ServerContext* /*context*/,
                                 const v1::InfoRequest* /*request*/, v1::InfoResponse* response) {
  response->set_version(TOLGRASP_VERSION);
  response->set_cores(std::max(1u, std::thread::hardware_concurrency()));
  response->set_threads(static_cast<std::uint32_t>(options_.threads));
  response->set_hostname(Hostname());
  response->set_shards_served(served_.load());
  response->set_shards_cancelled(cancelled_.load());
  response->set_shards_in_flight(in_flight_.load());
  const JobCache::Stats cache = cache_.stats();
  response->set_job_cache_hits(cache.hits);
  response->set_job_cache_misses(cache.misses);
  response->set_job_cache_entries(cache.entries);
  response->set_job_cache_bytes(cache.bytes);
  response->set_batches_served(batches_.load());
  response->set_max_batch_shards(options_.max_batch_shards);
  response->set_max_message_bytes(options_.max_message_bytes);
  response->set_job_cache_disabled(options_.cache_bytes == 0);
  return grpc::Status::OK;
}

}  // namespace tolgrasp::worker
