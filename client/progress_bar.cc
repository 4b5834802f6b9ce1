#include "client/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace tolgrasp::cli {
namespace {

// Redraw rate on a terminal (smooth, yet cheap) and line rate in a log (readable, yet alive).
constexpr auto kTtyInterval = std::chrono::milliseconds(100);
constexpr auto kLogInterval = std::chrono::seconds(2);
constexpr int kBarWidth = 28;

std::string Seconds(double s) {
  char buffer[32];
  if (s < 60) {
    std::snprintf(buffer, sizeof(buffer), "%.1f s", s);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%d:%02d min", static_cast<int>(s) / 60,
                  static_cast<int>(s) % 60);
  }
  return buffer;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, std::string unit, bool quiet)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      quiet_(quiet),
      tty_(isatty(fileno(stderr)) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(std::uint64_t done, std::uint64_t total, const std::string& detail) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (quiet_ || finished_) return;
  done_ = done;
  total_ = total;
  detail_ = detail;
  const auto now = std::chrono::steady_clock::now();
  const std::chrono::steady_clock::duration interval =
      tty_ ? std::chrono::steady_clock::duration(kTtyInterval)
           : std::chrono::steady_clock::duration(kLogInterval);
  if (now - last_draw_ < interval) return;
  last_draw_ = now;
  DrawLocked(false);
}

void ProgressBar::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (quiet_ || finished_) return;
  finished_ = true;
  // A run short enough to never have drawn leaves no trace in a log.
  if (tty_ && drawn_) {
    DrawLocked(true);
    std::fputc('\n', stderr);
  } else if (!tty_ && drawn_) {
    DrawLocked(true);
  }
  std::fflush(stderr);
}

void ProgressBar::DrawLocked(bool final_draw) {
  drawn_ = true;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction =
      total_ == 0 ? 0.0
                  : std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_));
  std::string eta;
  if (!final_draw && done_ > 0 && done_ < total_) {
    eta = ", ETA " + Seconds(elapsed * (1.0 - fraction) / fraction);
  }
  char counts[160];
  std::snprintf(counts, sizeof(counts), "%3.0f%% %llu/%llu %s, %s", 100.0 * fraction,
                static_cast<unsigned long long>(done_), static_cast<unsigned long long>(total_),
                unit_.c_str(), Seconds(elapsed).c_str());
  std::string line = label_ + " ";
  if (tty_) {
    const int filled = static_cast<int>(fraction * kBarWidth + 0.5);
    line = "\r\033[K" + line + "[" + std::string(static_cast<std::size_t>(filled), '#') +
           std::string(static_cast<std::size_t>(kBarWidth - filled), '.') + "] ";
  }
  line += counts + eta;
  if (!detail_.empty()) line += ", " + detail_;
  if (!tty_) line += "\n";
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
}

}  // namespace tolgrasp::cli
