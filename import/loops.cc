#include "import/loops.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/format.h"

namespace tolgrasp {
namespace {

// Union-find over segment ends, end 2 s is segment s's a, end 2 s + 1 its b.
class Nodes {
 public:
  explicit Nodes(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t Find(std::size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  // The smaller index becomes the root, so a node's root is its first end in input order.
  void Join(std::size_t i, std::size_t j) {
    i = Find(i);
    j = Find(j);
    if (i == j) return;
    if (j < i) std::swap(i, j);
    parent_[j] = i;
  }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace

bool IsDegenerateSegment(const DrawingSegment& segment, double join_tolerance) {
  if (segment.arc && segment.arc->IsFullCircle()) return false;
  if ((segment.b - segment.a).norm() > join_tolerance) return false;
  // A short chord with a long arc over it (an arc of almost a full turn) is a loop of its own.
  return !segment.arc || std::abs(segment.arc->sweep) < kFullTurn / 2;
}

Result<std::vector<Loop>> AssembleLoops(std::span<const DrawingSegment> segments,
                                        double join_tolerance) {
  const std::size_t m = segments.size();
  auto end_point = [&](std::size_t end) -> const Vec2& {
    return end % 2 == 0 ? segments[end / 2].a : segments[end / 2].b;
  };
  Nodes nodes(2 * m);
  for (std::size_t s = 0; s < m; ++s) {
    if (IsDegenerateSegment(segments[s], join_tolerance)) nodes.Join(2 * s, 2 * s + 1);
  }
  // Join ends within the tolerance: sweep over ends sorted by x.
  std::vector<std::size_t> order(2 * m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    const double xi = end_point(i).x(), xj = end_point(j).x();
    return xi < xj || (xi == xj && i < j);
  });
  for (std::size_t u = 0; u < order.size(); ++u) {
    for (std::size_t w = u + 1;
         w < order.size() && end_point(order[w]).x() - end_point(order[u]).x() <= join_tolerance;
         ++w) {
      if ((end_point(order[w]) - end_point(order[u])).norm() <= join_tolerance) {
        nodes.Join(order[u], order[w]);
      }
    }
  }
  // Incident ends of every node, degenerate segments left out.
  std::vector<std::vector<std::size_t>> incident(2 * m);
  for (std::size_t s = 0; s < m; ++s) {
    if (IsDegenerateSegment(segments[s], join_tolerance)) continue;
    incident[nodes.Find(2 * s)].push_back(2 * s);
    incident[nodes.Find(2 * s + 1)].push_back(2 * s + 1);
  }
  for (std::size_t end = 0; end < 2 * m; ++end) {
    const std::size_t node = nodes.Find(end);
    if (node != end || incident[node].empty()) continue;
    const std::vector<std::size_t>& ends = incident[node];
    if (ends.size() == 1) {
      // The nearest other free end says how far the gap is.
      std::size_t free_ends = 0;
      double nearest = std::numeric_limits<double>::infinity();
      Vec2 nearest_point = Vec2::Zero();
      for (std::size_t other = 0; other < 2 * m; ++other) {
        if (nodes.Find(other) != other || incident[other].size() != 1) continue;
        ++free_ends;
        if (other == node) continue;
        const double d = (end_point(other) - end_point(node)).norm();
        if (d < nearest) {
          nearest = d;
          nearest_point = end_point(other);
        }
      }
      std::string message = "open outline: " + segments[node / 2].source + " ends at " +
                            FormatPoint(end_point(node)) + " with no other segment end within " +
                            FormatDouble(join_tolerance);
      if (std::isfinite(nearest)) {
        message += " (the nearest free end is " + FormatPoint(nearest_point) + ", " +
                   FormatDouble(nearest) + " away; --join-tolerance joins ends that close)";
      }
      message += ", got " + std::to_string(free_ends) + " free ends";
      return Status::InvalidArgument(message);
    }
    if (ends.size() > 2) {
      std::string sources;
      for (std::size_t e : ends) sources += (sources.empty() ? "" : ", ") + segments[e / 2].source;
      return Status::InvalidArgument("outline branches: " + std::to_string(ends.size()) +
                                     " segment ends meet at " + FormatPoint(end_point(node)) +
                                     " (a part outline is a set of closed loops), got " +
                                     sources);
    }
  }
  // Walk: every node has exactly two ends.
  std::vector<bool> used(m, false);
  std::vector<Loop> loops;
  for (std::size_t first = 0; first < m; ++first) {
    if (used[first] || IsDegenerateSegment(segments[first], join_tolerance)) continue;
    Loop loop;
    std::size_t end = 2 * first;  // leave through the other end of this one
    while (true) {
      const std::size_t s = end / 2;
      used[s] = true;
      const bool reversed = end % 2 == 1;
      const std::size_t exit = reversed ? 2 * s : 2 * s + 1;
      const std::size_t node_in = nodes.Find(end), node_out = nodes.Find(exit);
      loop.push_back({s, reversed, end_point(node_in), end_point(node_out)});
      const std::vector<std::size_t>& ends = incident[node_out];
      const std::size_t next = ends[0] == exit ? ends[1] : ends[0];
      if (used[next / 2]) break;  // back at the start
      end = next;
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace tolgrasp
