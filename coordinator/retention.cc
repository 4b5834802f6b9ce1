#include "coordinator/retention.h"

#include <cctype>

#include "proto/log.h"

namespace tolgrasp::coordinator {

Result<std::chrono::seconds> ParseDuration(const std::string& text, const std::string& flag) {
  const auto bad = [&] {
    return Status::InvalidArgument(
        flag + ": expected a duration such as 7d, 12h, 30m, 45s or 0, got '" + text + "'");
  };
  if (text.empty()) return bad();
  std::size_t digits = 0;
  while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) ++digits;
  if (digits == 0 || digits > 12 || text.size() - digits > 1) return bad();
  const std::int64_t value = std::stoll(text.substr(0, digits));
  const char unit = digits < text.size() ? text[digits] : 's';
  std::int64_t scale = 1;
  switch (unit) {
    case 's':
      scale = 1;
      break;
    case 'm':
      scale = 60;
      break;
    case 'h':
      scale = 3600;
      break;
    case 'd':
      scale = 86400;
      break;
    default:
      return bad();
  }
  return std::chrono::seconds(value * scale);
}

void Retention::Start() {
  if (retain_.count() == 0) return;
  thread_ = std::thread([this] {
    std::unique_lock lock(mu_);
    while (!stop_) {
      lock.unlock();
      SweepOnce();
      lock.lock();
      cv_.wait_for(lock, period_, [this] { return stop_; });
    }
  });
}

void Retention::Stop() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::size_t Retention::SweepOnce() {
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  Result<std::size_t> deleted =
      store_.DeleteEndedBefore(now - static_cast<double>(retain_.count()));
  if (!deleted.ok()) {
    log::Event("coordinator", "retention sweep failed", {{"error", deleted.status().message()}});
    return 0;
  }
  if (deleted.value() > 0) {
    log::Event("coordinator", "retention: deleted finished jobs",
               {{"jobs", std::to_string(deleted.value())},
                {"retain_seconds", std::to_string(retain_.count())}});
  }
  return deleted.value();
}

}  // namespace tolgrasp::coordinator
