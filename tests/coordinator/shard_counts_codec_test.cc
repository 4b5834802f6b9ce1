// coordinator/shard_counts_codec.h: the compact layout round-trips every ShardCounts (random
// counts, runs of zeros and of full counts, huge values, empty lists, counts above evaluated),
// the legacy layout of earlier databases still decodes, and damaged bytes are refused rather
// than misread. Sizes are checked on paper for hand-built cases.
#include "coordinator/shard_counts_codec.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>

namespace tolgrasp::coordinator {
namespace {

ShardCounts Make(std::vector<std::uint64_t> successes, std::uint64_t evaluated,
                 std::uint64_t rejected) {
  ShardCounts counts;
  counts.successes = std::move(successes);
  counts.evaluated = evaluated;
  counts.rejected = rejected;
  return counts;
}

void ExpectSame(const ShardCounts& a, const ShardCounts& b) {
  EXPECT_EQ(a.successes, b.successes);
  EXPECT_EQ(a.evaluated, b.evaluated);
  EXPECT_EQ(a.rejected, b.rejected);
}

void ExpectRoundTrip(const ShardCounts& counts) {
  const std::string compact = EncodeShardCounts(counts);
  Result<ShardCounts> back = DecodeShardCounts(compact);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ExpectSame(back.value(), counts);
  Result<ShardCounts> legacy = DecodeShardCounts(EncodeShardCountsLegacy(counts));
  ASSERT_TRUE(legacy.ok()) << legacy.status().message();
  ExpectSame(legacy.value(), counts);
}

TEST(ShardCountsCodec, HandBuiltLayoutIsAsDocumented) {
  // evaluated 10, rejected 1 (full = 9): [0 0 0 9 9 4 40]
  const std::string bytes = EncodeShardCounts(Make({0, 0, 0, 9, 9, 4, 40}, 10, 1));
  const std::string expected = {
      '\x00', '\x01',          // marker, version
      '\x0a', '\x01', '\x07',  // evaluated 10, rejected 1, n 7
      '\x09',                  // kind 1 (zeros), v = 2: a run of 3      -> 1 | 2 << 2
      '\x06',                  // kind 2 (full), v = 1: a run of 2       -> 2 | 1 << 2
      '\x10',                  // kind 0, v = 4                          -> 0 | 4 << 2
      '\xa0', '\x01',          // kind 0, v = 40: low 5 bits 8, then 40 >> 5 = 1
  };
  EXPECT_EQ(bytes, expected);
  Result<ShardCounts> back = DecodeShardCounts(bytes);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->successes, (std::vector<std::uint64_t>{0, 0, 0, 9, 9, 4, 40}));
}

TEST(ShardCountsCodec, EdgeCasesRoundTrip) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  ExpectRoundTrip(Make({}, 0, 0));                                        // nothing at all
  ExpectRoundTrip(Make({}, 5, 2));                                        // no candidates
  ExpectRoundTrip(Make(std::vector<std::uint64_t>(70'000, 0), 100, 0));   // all zeros
  ExpectRoundTrip(Make(std::vector<std::uint64_t>(70'000, 97), 100, 3));  // all full
  ExpectRoundTrip(Make({0, 0, 0}, 0, 0));                                 // full == 0 == zeros
  ExpectRoundTrip(Make({kMax, kMax - 1, 0, kMax, 1ull << 63, (1ull << 32) + 5}, kMax, 0));
  ExpectRoundTrip(Make({kMax, 3, kMax}, kMax, kMax));  // full = 0
  ExpectRoundTrip(Make({7, 12, 99}, 5, 9));            // rejected > evaluated, counts > evaluated
  ExpectRoundTrip(Make({31, 32, 33, 4095, 4096, 127, 128, 16383, 16384}, 1ull << 40, 0));
}

TEST(ShardCountsCodec, RandomCountsRoundTrip) {
  std::mt19937_64 rng(20261221);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::uint64_t evaluated =
        trial % 7 == 0 ? rng() : std::uniform_int_distribution<std::uint64_t>(0, 5000)(rng);
    const std::uint64_t rejected =
        evaluated == 0 ? 0 : std::uniform_int_distribution<std::uint64_t>(0, evaluated)(rng);
    const std::uint64_t full = evaluated - rejected;
    const std::size_t n = std::uniform_int_distribution<std::size_t>(0, 300)(rng);
    ShardCounts counts = Make({}, evaluated, rejected);
    while (counts.successes.size() < n) {
      const std::size_t run = std::uniform_int_distribution<std::size_t>(1, 20)(rng);
      const int what = std::uniform_int_distribution<int>(0, 4)(rng);
      for (std::size_t r = 0; r < run && counts.successes.size() < n; ++r) {
        counts.successes.push_back(what == 0   ? 0
                                   : what == 1 ? full
                                   : what == 2 ? rng()
                                               : std::uniform_int_distribution<std::uint64_t>(
                                                     0, std::max<std::uint64_t>(full, 1))(rng));
      }
    }
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectRoundTrip(counts);
  }
}

TEST(ShardCountsCodec, TypicalShardIsFarSmallerThanTheLegacyLayout) {
  // 70,000 candidates of a shard of 500 perturbations, 2 rejected: most grasps never or always
  // close; 5% in between.
  std::mt19937_64 rng(7);
  ShardCounts counts = Make({}, 500, 2);
  for (int i = 0; i < 70'000; ++i) {
    const int u = static_cast<int>(rng() % 100);
    const bool edge_block = (i / 40) % 3 == 0;  // neighbours (one contact's angles) agree
    counts.successes.push_back(u < 5 ? rng() % 499 : edge_block ? 498 : 0);
  }
  const std::size_t compact = EncodeShardCounts(counts).size();
  const std::size_t legacy = EncodeShardCountsLegacy(counts).size();
  EXPECT_LT(compact * 8, legacy) << compact << " vs " << legacy;
}

TEST(ShardCountsCodec, DamagedBytesAreRefused) {
  const std::string good = EncodeShardCounts(Make({0, 0, 5, 7, 7, 1000}, 10, 3));
  ASSERT_TRUE(DecodeShardCounts(good).ok());
  for (std::size_t cut = 1; cut < good.size(); ++cut) {
    EXPECT_FALSE(DecodeShardCounts(good.substr(0, cut)).ok()) << "cut at " << cut;
  }
  EXPECT_FALSE(DecodeShardCounts(good + std::string(1, '\x00')).ok());           // trailing byte
  EXPECT_FALSE(DecodeShardCounts(std::string("\x00\x02\x01\x00\x00", 5)).ok());  // version 2
  // n = 2, then kind 3.
  EXPECT_FALSE(DecodeShardCounts(std::string("\x00\x01\x05\x00\x02\x03", 6)).ok());
  // n = 2, then a run of 3 zeros.
  EXPECT_FALSE(DecodeShardCounts(std::string("\x00\x01\x05\x00\x02\x09", 6)).ok());
  // A run of full counts with rejected (6) > evaluated (5).
  EXPECT_FALSE(DecodeShardCounts(std::string("\x00\x01\x05\x06\x01\x02", 6)).ok());
  // A literal beyond 64 bits: 5 + 9 * 7 = 68 bits with the top ones set.
  EXPECT_FALSE(DecodeShardCounts(std::string("\x00\x01\x05\x00\x01\xfc\xff\xff\xff\xff\xff\xff"
                                             "\xff\xff\x7f",
                                             15))
                   .ok());
  // A length that would allocate far more than any job has.
  EXPECT_FALSE(DecodeShardCounts(std::string("\x00\x01\x05\x00\xff\xff\xff\xff\x0f", 9)).ok());
  EXPECT_FALSE(DecodeShardCounts("\x0a\x05garbage").ok());  // legacy layout, damaged
}

}  // namespace
}  // namespace tolgrasp::coordinator
