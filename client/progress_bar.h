// Progress on stderr for long commands. On a terminal: one line redrawn in place (at most
// 10 times a second) with a bar, counts, rate and ETA. Not a terminal (logs, CI): a plain
// line at most every 2 seconds. Quiet: nothing. Thread-safe: Update may be called from any
// thread (calls are serialised by an internal mutex).
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace tolgrasp::cli {

class ProgressBar {
 public:
  // `label` precedes the bar ("plan", "job 3f2a", ...); `unit` names what is counted
  // ("perturbations").
  ProgressBar(std::string label, std::string unit, bool quiet);
  ~ProgressBar();  // calls Finish()
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // done of total units; `detail` is appended (e.g. "round 2/3, 41 active, Q* 0.93").
  void Update(std::uint64_t done, std::uint64_t total, const std::string& detail = "");
  // Draws the final state once and ends the line. Idempotent.
  void Finish();

  bool is_tty() const { return tty_; }

 private:
  void DrawLocked(bool final_draw);

  std::mutex mutex_;
  std::string label_, unit_;
  bool quiet_ = false, tty_ = false, finished_ = false, drawn_ = false;
  std::uint64_t done_ = 0, total_ = 0;
  std::string detail_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace tolgrasp::cli
