#include "worker/job_cache.h"

namespace tolgrasp::worker {

std::size_t EstimateBytes(const JobModel& model) {
  // Per vertex: the outline point, its input index and its covariance; per candidate: a Grasp.
  // 1 KiB covers the fixed parts (the structs themselves, allocator overhead).
  const std::size_t vertices = model.tolerance.vertex_covariance.size();
  return 1024 + vertices * (sizeof(Vec2) + sizeof(int) + sizeof(Mat2)) +
         model.candidates.size() * sizeof(Grasp);
}

std::shared_ptr<const CachedJob> JobCache::LookupLocked(const std::string& digest) {
  const auto it = index_.find(digest);
  if (it == index_.end()) return nullptr;
  entries_.splice(entries_.begin(), entries_, it->second);
  return it->second->job;
}

JobCache::Value JobCache::Get(const std::string& digest, const Resolver& resolve) {
  std::promise<Value> promise;
  {
    std::unique_lock lock(mu_);
    if (std::shared_ptr<const CachedJob> job = LookupLocked(digest)) {
      ++hits_;
      return job;
    }
    ++misses_;
    if (const auto it = resolving_.find(digest); it != resolving_.end()) {
      std::shared_future<Value> pending = it->second;
      lock.unlock();
      return pending.get();
    }
    resolving_.emplace(digest, promise.get_future().share());
  }
  Value resolved = resolve();
  {
    std::lock_guard lock(mu_);
    resolving_.erase(digest);
    if (resolved.ok() && resolved.value()->bytes <= capacity_bytes_ &&
        index_.find(digest) == index_.end()) {
      bytes_ += resolved.value()->bytes;
      entries_.push_front(Entry{digest, resolved.value()});
      index_.emplace(digest, entries_.begin());
      while (bytes_ > capacity_bytes_) {
        bytes_ -= entries_.back().job->bytes;
        index_.erase(entries_.back().digest);
        entries_.pop_back();
      }
    }
  }
  promise.set_value(resolved);
  return resolved;
}

std::shared_ptr<const CachedJob> JobCache::Find(const std::string& digest) {
  std::unique_lock lock(mu_);
  if (std::shared_ptr<const CachedJob> job = LookupLocked(digest)) {
    ++hits_;
    return job;
  }
  ++misses_;
  const auto it = resolving_.find(digest);
  if (it == resolving_.end()) return nullptr;
  std::shared_future<Value> pending = it->second;
  lock.unlock();
  const Value& value = pending.get();
  return value.ok() ? value.value() : nullptr;
}

JobCache::Stats JobCache::stats() const {
  std::lock_guard lock(mu_);
  return Stats{hits_, misses_, entries_.size(), bytes_};
}

}  // namespace tolgrasp::worker
