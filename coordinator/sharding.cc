#include "coordinator/sharding.h"

#include <algorithm>

namespace tolgrasp::coordinator {

std::vector<IndexRange> SplitEven(IndexRange range, std::uint64_t parts) {
  std::vector<IndexRange> out;
  const std::uint64_t n = range.size();
  parts = std::clamp<std::uint64_t>(parts, 1, std::max<std::uint64_t>(n, 1));
  std::uint64_t begin = range.begin;
  for (std::uint64_t i = 0; i < parts && begin < range.end; ++i) {
    const std::uint64_t size = n / parts + (i < n % parts ? 1 : 0);
    out.push_back({begin, begin + size});
    begin += size;
  }
  return out;
}

std::vector<IndexRange> SplitBySize(IndexRange range, std::uint64_t size) {
  std::vector<IndexRange> out;
  size = std::max<std::uint64_t>(size, 1);
  for (std::uint64_t begin = range.begin; begin < range.end; begin += size) {
    out.push_back({begin, std::min(range.end, begin + size)});
  }
  return out;
}

std::vector<IndexRange> MergeRanges(std::vector<IndexRange> ranges) {
  std::sort(ranges.begin(), ranges.end(),
            [](const IndexRange& a, const IndexRange& b) { return a.begin < b.begin; });
  std::vector<IndexRange> out;
  for (const IndexRange& r : ranges) {
    if (r.size() == 0) continue;
    if (!out.empty() && r.begin <= out.back().end) {
      out.back().end = std::max(out.back().end, r.end);
    } else {
      out.push_back(r);
    }
  }
  return out;
}

std::vector<IndexRange> Uncovered(IndexRange range, std::vector<IndexRange> covered) {
  std::vector<IndexRange> out;
  std::uint64_t cursor = range.begin;
  for (const IndexRange& r : MergeRanges(std::move(covered))) {
    if (r.end <= cursor) continue;
    if (r.begin > cursor) out.push_back({cursor, std::min(r.begin, range.end)});
    cursor = std::max(cursor, r.end);
    if (cursor >= range.end) break;
  }
  if (cursor < range.end) out.push_back({cursor, range.end});
  return out;
}

std::uint64_t AutoShardSize(std::uint64_t unit_size, std::uint64_t slots,
                            std::uint64_t shards_per_slot) {
  // No slot known yet (no healthy worker): size for one, the shards wait in the queue.
  const std::uint64_t shards =
      std::max<std::uint64_t>(1, std::max<std::uint64_t>(1, slots) * shards_per_slot);
  return std::max<std::uint64_t>(1, (unit_size + shards - 1) / shards);
}

UsedRanges SplitUsedRanges(const std::vector<IndexRange>& used, std::uint64_t n) {
  UsedRanges out;
  for (const IndexRange& r : used) (r.begin < n ? out.selection : out.confirmation).push_back(r);
  out.selection = MergeRanges(std::move(out.selection));
  out.confirmation = MergeRanges(std::move(out.confirmation));
  return out;
}

}  // namespace tolgrasp::coordinator
