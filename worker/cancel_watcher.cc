#include "worker/cancel_watcher.h"

namespace tolgrasp::worker {

CancelWatcher::CancelWatcher(std::chrono::milliseconds period)
    : period_(period), thread_([this] { Run(); }) {}

CancelWatcher::~CancelWatcher() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

std::uint64_t CancelWatcher::Register(grpc::ServerContext* context, std::atomic<bool>* flag) {
  std::lock_guard lock(mu_);
  if (cancel_all_) flag->store(true);
  const std::uint64_t id = next_id_++;
  entries_.emplace(id, Entry{context, flag});
  cv_.notify_all();
  return id;
}

void CancelWatcher::Unregister(std::uint64_t id) {
  std::lock_guard lock(mu_);
  entries_.erase(id);
}

void CancelWatcher::CancelAll() {
  std::lock_guard lock(mu_);
  cancel_all_ = true;
  for (auto& [id, entry] : entries_) entry.flag->store(true);
}

void CancelWatcher::Run() {
  std::unique_lock lock(mu_);
  while (!stop_) {
    if (entries_.empty()) {
      cv_.wait(lock, [this] { return stop_ || !entries_.empty(); });
      continue;
    }
    for (auto& [id, entry] : entries_) {
      if (entry.context->IsCancelled()) entry.flag->store(true);
    }
    cv_.wait_for(lock, period_, [this] { return stop_; });
  }
}

}  // namespace tolgrasp::worker
