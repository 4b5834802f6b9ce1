// coordinator/sharding.h: every cut covers its range exactly, in order, without overlap, and
// Uncovered/MergeRanges agree with a per-index model.
#include "coordinator/sharding.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace tolgrasp::coordinator {
namespace {

void ExpectExactCover(IndexRange range, const std::vector<IndexRange>& parts) {
  std::uint64_t cursor = range.begin;
  for (const IndexRange& p : parts) {
    EXPECT_EQ(p.begin, cursor);
    EXPECT_GT(p.end, p.begin);
    cursor = p.end;
  }
  EXPECT_EQ(cursor, range.end);
}

TEST(Sharding, SplitEvenIsBalancedAndExact) {
  for (std::uint64_t size : {1u, 7u, 100u, 101u}) {
    for (std::uint64_t parts : {1u, 3u, 10u, 200u}) {
      const IndexRange range{50, 50 + size};
      const std::vector<IndexRange> cut = SplitEven(range, parts);
      ExpectExactCover(range, cut);
      EXPECT_EQ(cut.size(), std::min(size, parts));
      std::uint64_t lo = size, hi = 0;
      for (const IndexRange& p : cut) {
        lo = std::min(lo, p.size());
        hi = std::max(hi, p.size());
      }
      EXPECT_LE(hi - lo, 1u) << size << " into " << parts;
    }
  }
}

TEST(Sharding, SplitBySizeIsExact) {
  const IndexRange range{10, 1010};
  for (std::uint64_t size : {1u, 7u, 1000u, 5000u}) {
    const std::vector<IndexRange> cut = SplitBySize(range, size);
    ExpectExactCover(range, cut);
    for (std::size_t i = 0; i + 1 < cut.size(); ++i) EXPECT_EQ(cut[i].size(), size);
  }
  EXPECT_TRUE(SplitBySize({5, 5}, 3).empty());
}

TEST(Sharding, UncoveredMatchesAPerIndexModel) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 200; ++trial) {
    const IndexRange range{20, 20 + rng() % 60};
    std::vector<IndexRange> covered;
    std::vector<bool> model(100, false);
    const int count = static_cast<int>(rng() % 5);
    for (int i = 0; i < count; ++i) {
      const std::uint64_t b = range.begin + rng() % (range.size() + 1);
      const std::uint64_t e = std::min<std::uint64_t>(range.end, b + rng() % 15);
      covered.push_back({b, e});
      for (std::uint64_t k = b; k < e; ++k) model[k] = true;
    }
    std::vector<bool> got(100, false);
    std::uint64_t last_end = 0;
    for (const IndexRange& r : Uncovered(range, covered)) {
      EXPECT_GE(r.begin, last_end);
      EXPECT_GT(r.end, r.begin);
      last_end = r.end;
      for (std::uint64_t k = r.begin; k < r.end; ++k) got[k] = true;
    }
    for (std::uint64_t k = range.begin; k < range.end; ++k) EXPECT_EQ(got[k], !model[k]) << k;
    for (const IndexRange& r : MergeRanges(covered)) {
      for (std::uint64_t k = r.begin; k < r.end; ++k) EXPECT_TRUE(model[k]) << k;
    }
  }
}

TEST(Sharding, AutoShardSizeGivesAboutTheTargetShardCount) {
  EXPECT_EQ(AutoShardSize(1000, 2, 4), 125u);
  EXPECT_EQ(AutoShardSize(1001, 2, 4), 126u);
  EXPECT_EQ(AutoShardSize(3, 8, 4), 1u);
  EXPECT_EQ(AutoShardSize(1000, 0, 4), 250u);  // no slots known yet: still sane
}

TEST(Sharding, UsedRangesAreSplitAtNBeforeMerging) {
  // First-k kept [400, 600) of the selection's last unit and [600, 700) of the confirmation's:
  // they touch at N = 600 and must not merge across it.
  const UsedRanges used =
      SplitUsedRanges({{600, 700}, {0, 200}, {400, 600}, {200, 400}, {800, 900}}, 600);
  ASSERT_EQ(used.selection.size(), 1u);
  EXPECT_EQ(used.selection[0].begin, 0u);
  EXPECT_EQ(used.selection[0].end, 600u);
  ASSERT_EQ(used.confirmation.size(), 2u);
  EXPECT_EQ(used.confirmation[0].begin, 600u);
  EXPECT_EQ(used.confirmation[0].end, 700u);
  EXPECT_EQ(used.confirmation[1].begin, 800u);
  EXPECT_EQ(used.confirmation[1].end, 900u);
}

}  // namespace
}  // namespace tolgrasp::coordinator
