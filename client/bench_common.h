// What `tolgrasp bench scale` (measured runs) and `tolgrasp bench simulate` (simulated runs)
// share, so both read their node lists and report a repeat series the same way: the --nodes
// list and the mean and sample standard deviation of repeated timings.
#pragma once

#include <cmath>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "client/commands.h"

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

// "--nodes 1,2,4": node counts in [1, 100000], in the order given; UsageError naming --nodes
// and the bad item (or an empty list) otherwise.
inline std::vector<int> ParseNodeList(const std::string& text) {
  std::vector<int> nodes;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    std::size_t used = 0;
    int n = 0;
    try {
      n = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || n < 1 || n > 100000) {
      throw UsageError("--nodes: expected node counts in [1, 100000] like 1,10,500, got '" + item +
                       "'");
    }
    nodes.push_back(n);
  }
  if (nodes.empty()) throw UsageError("--nodes: give at least one node count");
  return nodes;
}

}  // namespace tolgrasp::cli
