#include "coordinator/clock.h"

namespace tolgrasp::coordinator {
namespace {

class SystemClocks final : public TimeSource {
 public:
  time_point Now() const override { return std::chrono::steady_clock::now(); }
  std::chrono::system_clock::time_point SystemNow() const override {
    return std::chrono::system_clock::now();
  }
};

}  // namespace

TimeSource& RealClock() {
  static SystemClocks clock;
  return clock;
}

}  // namespace tolgrasp::coordinator
