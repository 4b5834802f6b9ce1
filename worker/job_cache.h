// The worker's cache of resolved jobs, keyed by the job's content name (proto/job_digest.h:
// SHA-256 of its JobSpec, or of the spec and candidate list for requests of the older protocol
// that carry one) and bounded by bytes (LRU, --cache-mb). A job is split into many shards that
// all name the same job; resolving it (validation, candidate generation) once per job instead
// of once per shard is the difference between a shard costing the RPC and costing a candidate
// generation, and it lets the coordinator send the part and job to a worker once. The worker
// stays stateless in meaning: an entry is a pure function of its name, and a name is only ever
// entered for a spec the worker hashed itself, so evicting or never having an entry changes
// nothing but time (a shard naming an unknown job is answered "job unknown" and comes back
// with the spec).
//
// Thread safety: every method may be called from any thread. Concurrent requests for one name
// resolve it once: the others wait for that resolution (Get and Find alike).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "proto/convert.h"

namespace tolgrasp::worker {

struct CachedJob {
  JobModel model;                         // candidates from the request if it had any
  std::uint64_t perturbations_total = 0;  // PerturbationIndexEnd: N, + C if it may be confirmed
  std::size_t bytes = 0;                  // EstimateBytes: what it holds in memory, about
};

// What a resolved job occupies: the vectors of its part, tolerance and candidates.
std::size_t EstimateBytes(const JobModel& model);

class JobCache {
 public:
  explicit JobCache(std::size_t capacity_bytes) : capacity_bytes_(capacity_bytes) {}

  using Value = Result<std::shared_ptr<const CachedJob>>;
  using Resolver = std::function<Value()>;
  // The entry named `digest`, resolving (and caching, if ok and it fits) on a miss. Errors are
  // not cached. An entry larger than the whole cache is returned but not kept. The name is
  // marked "resolving" before resolve() runs, so a resolver may itself check that its input
  // deserves the name (the worker hashes the spec there). A Get that waited on another's
  // resolution and got an error resolves with its own resolver. If resolve() throws, the mark is
  // removed and the waiters get an error before the exception propagates.
  Value Get(const std::string& digest, const Resolver& resolve);
  // The entry named `digest` if cached (or being resolved by a Get: then waits for it and
  // returns its outcome); nullptr if unknown or if that resolution failed.
  std::shared_ptr<const CachedJob> Find(const std::string& digest);

  struct Stats {
    std::uint64_t hits = 0, misses = 0;  // Find/Get answered from the cache or not
    std::size_t entries = 0, bytes = 0;  // held now
  };
  Stats stats() const;

 private:
  struct Entry {
    std::string digest;
    std::shared_ptr<const CachedJob> job;
  };
  // REQUIRES: mu_ held. The entry, moved to the front, or nullptr.
  std::shared_ptr<const CachedJob> LookupLocked(const std::string& digest);

  const std::size_t capacity_bytes_;
  mutable std::mutex mu_;
  std::list<Entry> entries_;  // most recently used first; guarded by mu_
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;  // guarded by mu_
  std::map<std::string, std::shared_future<Value>> resolving_;         // guarded by mu_
  std::size_t bytes_ = 0;                                              // guarded by mu_
  std::uint64_t hits_ = 0, misses_ = 0;                                // guarded by mu_
};

}  // namespace tolgrasp::worker
