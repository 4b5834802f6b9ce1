// A small LRU of resolved jobs, keyed by the exact bytes of the shard's job description
// (serialized JobSpec, plus the serialized candidates when the request carries them). A job
// is split into many shards that all carry the same JobSpec; resolving it (validation,
// candidate generation) once per job instead of once per shard is the difference between a
// shard costing the RPC and costing a candidate generation. The worker stays stateless in
// meaning: an entry is a pure function of its key, so evicting or never having it changes
// nothing but time.
//
// Thread safety: Get() may be called from any thread; concurrent misses on one key may both
// resolve (harmless: same value).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>

#include "proto/convert.h"

namespace tolgrasp::worker {

struct CachedJob {
  JobModel model;                         // candidates from the request if it had any
  std::uint64_t perturbations_total = 0;  // PerturbationIndexEnd: N, + C if it may be confirmed
};

class JobCache {
 public:
  explicit JobCache(std::size_t capacity) : capacity_(capacity) {}

  using Resolver = std::function<Result<std::shared_ptr<const CachedJob>>()>;
  // The entry for `key`, resolving (and caching, if ok) on a miss. Errors are not cached.
  Result<std::shared_ptr<const CachedJob>> Get(const std::string& key, const Resolver& resolve);

  std::uint64_t hits() const;
  std::uint64_t misses() const;

 private:
  struct Entry {
    std::size_t hash;
    std::string key;
    std::shared_ptr<const CachedJob> job;
  };
  const std::size_t capacity_;
  mutable std::mutex mu_;
  std::list<Entry> entries_;             // most recently used first; guarded by mu_
  std::uint64_t hits_ = 0, misses_ = 0;  // guarded by mu_
};

}  // namespace tolgrasp::worker
