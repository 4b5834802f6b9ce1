#include "coordinator/watch_hub.h"

#include <vector>

namespace tolgrasp::coordinator {
namespace {

using Clock = std::chrono::steady_clock;

bool Terminal(v1::JobState state) {
  return state == v1::JOB_STATE_DONE || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

}  // namespace

class WatchHub::Stream final : public grpc::ServerWriteReactor<v1::ProgressEvent> {
 public:
  Stream(WatchHub& hub, std::string id) : hub_(hub), job_id(std::move(id)) {}

  void OnWriteDone(bool ok) override {
    std::lock_guard lock(hub_.mu_);
    writing = false;
    if (!ok) broken = true;  // the client went away: finish
  }
  void OnCancel() override {
    std::lock_guard lock(hub_.mu_);
    broken = true;
  }
  void OnDone() override {
    hub_.Remove(this);
    delete this;
  }

  WatchHub& hub_;
  const std::string job_id;
  // Guarded by hub_.mu_:
  bool writing = false;   // a StartWrite is outstanding
  bool broken = false;    // cancelled, or a write failed
  bool finished = false;  // Finish (or StartWriteAndFinish) called: hands off
  bool first = true;
  std::uint64_t seen = 0;  // scheduler version of the last event
  Clock::time_point last_write{};
  v1::ProgressEvent event;  // the write in flight (must outlive it)
};

WatchHub::WatchHub(Scheduler& scheduler, Source source, std::chrono::milliseconds min_period,
                   std::chrono::milliseconds heartbeat)
    : scheduler_(scheduler),
      source_(std::move(source)),
      min_period_(min_period),
      heartbeat_(heartbeat),
      thread_([this] { Run(); }) {}

WatchHub::~WatchHub() {
  Shutdown();
  if (thread_.joinable()) thread_.join();
}

void WatchHub::Shutdown() { stopping_ = true; }

std::size_t WatchHub::open_streams() const {
  std::lock_guard lock(mu_);
  return streams_.size();
}

grpc::ServerWriteReactor<v1::ProgressEvent>* WatchHub::Open(const std::string& job_id,
                                                          grpc::Status refusal) {
  auto* stream = new Stream(*this, job_id);
  {
    std::lock_guard lock(mu_);
    streams_.insert(stream);  // OnDone removes it
    if (!stopping_ && refusal.ok()) return stream;
    stream->finished = true;
  }
  stream->Finish(refusal.ok() ? grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                             "the coordinator is shutting down")
                              : refusal);
  return stream;
}

void WatchHub::Remove(Stream* stream) {
  std::lock_guard lock(mu_);
  streams_.erase(stream);
  if (streams_.empty()) drained_.notify_all();
}

void WatchHub::Run() {
  std::uint64_t version = 0;
  std::optional<Clock::time_point> stop_deadline;
  constexpr std::chrono::milliseconds kMinPass{20};
  Clock::time_point last_pass{};
  for (;;) {
    const bool stopping = stopping_.load();
    if (!stopping) {
      // Coalesce bursts (thousands of shard completions a second): at most one pass per
      // kMinPass, then wait for a change or the tick.
      std::this_thread::sleep_until(last_pass + kMinPass);
      version = scheduler_.WaitForChange(version, kTick);
    }
    const Clock::time_point now = Clock::now();
    last_pass = now;

    // Decide under mu_ which streams need something; compute their events without it.
    struct Work {
      Stream* stream;
      bool finish_only;
    };
    std::vector<Work> work;
    {
      std::lock_guard lock(mu_);
      for (Stream* s : streams_) {
        if (s->finished || s->writing) continue;
        if (s->broken || stopping) {
          work.push_back({s, true});
        } else if (s->first || now - s->last_write >= heartbeat_ ||
                   (s->seen != version && now - s->last_write >= min_period_)) {
          work.push_back({s, false});
        }
      }
    }
    for (const Work& w : work) {
      // Only this thread finishes streams, so `w.stream` stays valid until it does.
      Next next;
      if (!w.finish_only) next = source_(w.stream->job_id);
      std::unique_lock lock(mu_);
      Stream& s = *w.stream;
      if (w.finish_only || s.broken) {
        s.finished = true;
        lock.unlock();
        s.Finish(grpc::Status::OK);
        continue;
      }
      if (!next.event) {
        s.finished = true;
        lock.unlock();
        s.Finish(next.status);
        continue;
      }
      s.event = std::move(*next.event);
      s.first = false;
      s.seen = version;
      s.last_write = now;
      if (Terminal(s.event.state())) {
        s.finished = true;
        lock.unlock();
        s.StartWriteAndFinish(&s.event, grpc::WriteOptions(), grpc::Status::OK);
      } else {
        s.writing = true;
        lock.unlock();
        s.StartWrite(&s.event);
      }
    }
    if (stopping) {
      // Streams with a write outstanding finish once it completes (the server's shutdown
      // cancels them); wait for all of them to be done, bounded.
      if (!stop_deadline) stop_deadline = Clock::now() + std::chrono::seconds(5);
      std::unique_lock lock(mu_);
      if (streams_.empty() || Clock::now() > *stop_deadline) return;
      drained_.wait_for(lock, kTick);
      if (streams_.empty()) return;
    }
  }
}

}  // namespace tolgrasp::coordinator
