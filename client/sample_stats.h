// Mean and sample standard deviation of repeated timings, shared by `tolgrasp bench scale`
// (measured runs) and `tolgrasp bench simulate` (simulated runs), so both report a repeat
// series the same way.
#pragma once

#include <cmath>
#include <vector>

namespace tolgrasp::cli {

struct Stat {
  double mean = 0, sd = 0;  // sd: the sample standard deviation (n - 1); 0 for one value
};

inline Stat Summarize(const std::vector<double>& values) {
  Stat s;
  if (values.empty()) return s;
  for (double v : values) s.mean += v;
  s.mean /= static_cast<double>(values.size());
  if (values.size() > 1) {
    double sq = 0;
    for (double v : values) sq += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(sq / static_cast<double>(values.size() - 1));
  }
  return s;
}

}  // namespace tolgrasp::cli
