// How a reduced shard's counts are stored (the shards table's `counts` column; the layout is in
// docs/operations.md "Persistence"). Success counts are dominated by runs of 0 (a grasp that
// never closes) and of evaluated - rejected (one that closes on every valid perturbation), so
// the compact layout writes runs of those as one token and every other count as a varint:
// a shard of 70,000 candidates takes a few hundred bytes to a few KB instead of ~180 KB.
//
// Layouts, told apart by the first byte:
//   compact  0x00 0x01, then varints evaluated, rejected, n (number of success counts), then
//            tokens until exactly n counts are covered. A token is a kind and a value v: the
//            first byte holds the kind in bits 0-1, v's low 5 bits in bits 2-6 and a
//            continuation flag in bit 7; continuation bytes carry 7 more bits of v each, as a
//            protobuf varint does. Kinds: 0 one count equal to v; 1 a run of v + 1 zeros;
//            2 a run of v + 1 counts equal to evaluated - rejected (needs rejected <= evaluated);
//            3 reserved (an error).
//   legacy   a serialized ShardResponse {successes, evaluated, rejected} (databases written
//            before the compact layout; its first byte is a field tag, never 0x00, or the blob
//            is empty). Read, never written.
// Encode(Decode(x)) is lossless for every ShardCounts, including counts above evaluated.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "core/shard.h"
#include "core/status.h"

namespace tolgrasp::coordinator {

// The compact layout.
std::string EncodeShardCounts(const ShardCounts& counts);
// The legacy layout (what databases of earlier versions hold; for tests and comparisons).
std::string EncodeShardCountsLegacy(const ShardCounts& counts);
// Either layout. Errors (Internal, naming what is wrong) on truncated or malformed bytes, or
// more than `max_counts` success counts (a damaged length must not allocate gigabytes).
Result<ShardCounts> DecodeShardCounts(std::string_view bytes, std::size_t max_counts = 1u << 26);

}  // namespace tolgrasp::coordinator
