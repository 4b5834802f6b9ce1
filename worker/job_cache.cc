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

namespace {

// Ends a resolution however resolve() ends: a throw (bad_alloc on a huge spec) erases the
// "resolving" entry and answers its waiters with an error, so the name can be resolved again
// and no later Get or Find meets a broken promise.
class ResolutionGuard {
 public:
  ResolutionGuard(std::mutex& mu, std::map<std::string, std::shared_future<JobCache::Value>>& map,
                  const std::string& digest, std::promise<JobCache::Value>& promise)
      : mu_(mu), map_(map), digest_(digest), promise_(promise) {}
  ResolutionGuard(const ResolutionGuard&) = delete;
  ResolutionGuard& operator=(const ResolutionGuard&) = delete;
  ~ResolutionGuard() {
    if (done_) return;
    {
      std::lock_guard lock(mu_);
      map_.erase(digest_);
    }
    promise_.set_value(JobCache::Value(Status::Internal("resolving the job failed (threw)")));
  }
  void Done() { done_ = true; }

 private:
  std::mutex& mu_;
  std::map<std::string, std::shared_future<JobCache::Value>>& map_;
  const std::string& digest_;
  std::promise<JobCache::Value>& promise_;
  bool done_ = false;
};

}  // namespace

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
      Value value = pending.get();
      // Another request's resolution failed (its spec did not hash to the name, or it threw):
      // that says nothing of this request's own spec, which is resolved in turn.
      if (value.ok()) return value;
      return Get(digest, resolve);
    }
    resolving_.emplace(digest, promise.get_future().share());
  }
  ResolutionGuard guard(mu_, resolving_, digest, promise);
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
  guard.Done();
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
