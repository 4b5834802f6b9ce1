#include "worker/worker_service.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <numeric>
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

Result<std::shared_ptr<const CachedJob>> WorkerService::Resolve(
    const v1::ShardRequest& request) {
  Result<ResolvedJob> resolved = ResolveJob(request.job(), options_.limits);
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
  if (request.candidates_size() > 0) {
    std::vector<Grasp> candidates;
    candidates.reserve(static_cast<std::size_t>(request.candidates_size()));
    for (int i = 0; i < request.candidates_size(); ++i) {
      const std::string field = "candidates[" + std::to_string(i) + "]";
      Result<Grasp> grasp = FromProto(request.candidates(i), field);
      if (!grasp.ok()) return grasp.status();
      candidates.push_back(grasp.value());
    }
    job->model.candidates = std::move(candidates);
  }
  job->bytes = EstimateBytes(job->model);
  return std::shared_ptr<const CachedJob>(std::move(job));
}

grpc::Status WorkerService::FindJob(const v1::ShardRequest& request,
                                    std::shared_ptr<const CachedJob>* job) {
  const auto resolve = [&] { return Resolve(request); };
  Result<std::shared_ptr<const CachedJob>> found = Status::Internal("unset");
  if (!request.job_hash().empty()) {
    const std::string& name = request.job_hash();
    if (name.size() != kJobDigestBytes) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "job_hash: must be the job's SHA-256 (32 bytes), got " +
                  std::to_string(name.size()) + " bytes"};
    }
    if (request.candidates_size() > 0) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "candidates: not allowed with job_hash (give explicit grasps in job.grasps)"};
    }
    if (!request.has_job()) {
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
      own = JobDigest(request.job());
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
    if (!request.has_job()) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "job: missing (a shard carries its whole job, or names it by job_hash)"};
    }
    found = cache_.Get(request.candidates_size() > 0
                           ? JobWithCandidatesDigest(request.job(), request.candidates())
                           : JobDigest(request.job()),
                       resolve);
  }
  if (!found.ok()) return ToGrpcStatus(found.status());
  *job = std::move(found).value();
  return grpc::Status::OK;
}

grpc::Status WorkerService::EvaluateShard(grpc::ServerContext* context,
                                          const v1::ShardRequest* request,
                                          v1::ShardResponse* response) {
  InFlight in_flight(in_flight_);
  const auto start = std::chrono::steady_clock::now();
  if (draining_.load()) return DrainingStatus("shutting down, shard not started");
  // The worker's own limits, on every request and before anything is built or cached: a
  // client-supplied candidate list is as bounded as a generated one.
  for (const auto& [field, size] :
       {std::pair<const char*, int>{"candidates", request->candidates_size()},
        std::pair<const char*, int>{"active", request->active_size()}}) {
    if (static_cast<std::size_t>(size) > options_.limits.max_candidates) {
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              std::string(field) + ": " + std::to_string(size) +
                  " entries exceed the limit max_candidates = " +
                  std::to_string(options_.limits.max_candidates) + " (worker --max-candidates)"};
    }
  }
  std::shared_ptr<const CachedJob> cached;
  if (grpc::Status s = FindJob(*request, &cached); !s.ok()) return s;
  const CachedJob& job = *cached;

  const v1::IndexRange& r = request->range();
  if (r.begin() >= r.end()) {
    return {grpc::StatusCode::INVALID_ARGUMENT, "range: must be non-empty [begin, end), got [" +
                                                    std::to_string(r.begin()) + ", " +
                                                    std::to_string(r.end()) + ")"};
  }
  if (r.end() > job.perturbations_total) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "range.end: " + std::to_string(r.end()) + " exceeds the job's " +
                std::to_string(job.perturbations_total) +
                " perturbation indices (N + confirmation)"};
  }
  const std::size_t num_candidates = job.model.candidates.size();
  std::vector<std::uint32_t> active(request->active().begin(), request->active().end());
  if (active.empty()) {
    active.resize(num_candidates);
    std::iota(active.begin(), active.end(), std::uint32_t{0});
  }
  for (std::size_t i = 0; i < active.size(); ++i) {
    if (active[i] >= num_candidates) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "active[" + std::to_string(i) + "]: candidate " + std::to_string(active[i]) +
                  " out of range (the job has " + std::to_string(num_candidates) + " candidates)"};
    }
    if (i > 0 && active[i] <= active[i - 1]) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "active[" + std::to_string(i) + "]: must be strictly ascending, got " +
                  std::to_string(active[i]) + " after " + std::to_string(active[i - 1])};
    }
  }
  // Threads: the worker's pool is shared by its concurrent shards (the coordinator sends up
  // to `threads` at once, each then runs on one); a lone shard gets all of them.
  const int concurrent = static_cast<int>(std::max<std::uint64_t>(1, in_flight_.load()));
  int threads = std::max(1, options_.threads / concurrent);
  if (request->threads() > 0) {
    threads = std::min(options_.threads, static_cast<int>(request->threads()));
  }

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

  response->mutable_successes()->Assign(counts->successes.begin(), counts->successes.end());
  response->set_evaluated(counts->evaluated);
  response->set_rejected(counts->rejected);
  response->set_compute_seconds(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  response->set_worker(options_.name);
  ++served_;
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
  return grpc::Status::OK;
}

}  // namespace tolgrasp::worker
