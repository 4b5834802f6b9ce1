#include "worker/job_cache.h"

namespace tolgrasp::worker {

Result<std::shared_ptr<const CachedJob>> JobCache::Get(const std::string& key,
                                                       const Resolver& resolve) {
  const std::size_t hash = std::hash<std::string>{}(key);
  {
    std::lock_guard lock(mu_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      // The hash only short-cuts the comparison; equality of the bytes decides.
      if (it->hash == hash && it->key == key) {
        entries_.splice(entries_.begin(), entries_, it);
        ++hits_;
        return entries_.front().job;
      }
    }
    ++misses_;
  }
  Result<std::shared_ptr<const CachedJob>> resolved = resolve();
  if (!resolved.ok() || capacity_ == 0) return resolved;
  std::lock_guard lock(mu_);
  entries_.push_front(Entry{hash, key, resolved.value()});
  while (entries_.size() > capacity_) entries_.pop_back();
  return resolved;
}

std::uint64_t JobCache::hits() const {
  std::lock_guard lock(mu_);
  return hits_;
}

std::uint64_t JobCache::misses() const {
  std::lock_guard lock(mu_);
  return misses_;
}

}  // namespace tolgrasp::worker
