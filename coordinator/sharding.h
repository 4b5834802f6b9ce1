// How a work unit's perturbation index range is cut into shards. Pure functions: the counts
// of a unit are integer sums over its shards, so any cut gives the same totals; these only
// decide balance and overhead.
#pragma once

#include <cstdint>
#include <vector>

#include "core/shard.h"

namespace tolgrasp::coordinator {

// `parts` (>= 1) nearly equal consecutive ranges covering `range` (the first range.size() %
// parts get one more); fewer if the range is shorter than `parts`.
std::vector<IndexRange> SplitEven(IndexRange range, std::uint64_t parts);

// Consecutive ranges of `size` (>= 1) covering `range`; the last may be shorter.
std::vector<IndexRange> SplitBySize(IndexRange range, std::uint64_t size);

// The parts of `range` not covered by `covered` (disjoint sub-ranges, any order), ascending.
std::vector<IndexRange> Uncovered(IndexRange range, std::vector<IndexRange> covered);

// Sorts and merges adjacent or overlapping ranges.
std::vector<IndexRange> MergeRanges(std::vector<IndexRange> ranges);

// First-k's reduced ranges split at n (the selection's total) into those of the selection,
// [0, n), and those of the held-out confirmation, [n, ...), each merged on its own. Ranges
// never straddle n (units do not), but a range ending at n and one starting there touch, and
// merging them first would straddle it.
struct UsedRanges {
  std::vector<IndexRange> selection;
  std::vector<IndexRange> confirmation;
};
UsedRanges SplitUsedRanges(const std::vector<IndexRange>& used, std::uint64_t n);

// Shard size for a synchronous unit of `unit_size` perturbations on `slots` worker slots:
// about `shards_per_slot` shards per slot, so a slow shard or worker delays the round by a
// fraction of a shard, not of the round. At least 1; `slots` 0 counts as 1.
std::uint64_t AutoShardSize(std::uint64_t unit_size, std::uint64_t slots,
                            std::uint64_t shards_per_slot);

}  // namespace tolgrasp::coordinator
