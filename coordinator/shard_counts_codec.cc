#include "coordinator/shard_counts_codec.h"

#include <algorithm>
#include <cstdint>

#include "proto/tolgrasp.pb.h"

namespace tolgrasp::coordinator {
namespace {

constexpr unsigned char kCompactMarker = 0x00;  // field number 0: no protobuf message starts so
constexpr unsigned char kCompactVersion = 0x01;

enum Kind : unsigned { kLiteral = 0, kZeros = 1, kFull = 2 };

void PutVarint(std::string& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

void PutToken(std::string& out, Kind kind, std::uint64_t v) {
  const bool more = v >= 32;
  out.push_back(static_cast<char>(kind | ((v & 31) << 2) | (more ? 0x80u : 0u)));
  if (more) PutVarint(out, v >> 5);
}

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  bool done() const { return at_ == bytes_.size(); }
  // A varint whose first `first_bits` bits were already read (from a token's first byte).
  bool Varint(std::uint64_t* v, unsigned shift = 0) {
    for (;;) {
      if (at_ == bytes_.size() || shift >= 64) return false;
      const auto byte = static_cast<unsigned char>(bytes_[at_++]);
      const std::uint64_t bits = byte & 0x7f;
      if (shift > 57 && (bits >> (64 - shift)) != 0) return false;  // beyond 64 bits
      *v |= bits << shift;
      if ((byte & 0x80) == 0) return true;
      shift += 7;
    }
  }
  bool Token(unsigned* kind, std::uint64_t* v) {
    if (at_ == bytes_.size()) return false;
    const auto byte = static_cast<unsigned char>(bytes_[at_++]);
    *kind = byte & 3;
    *v = (byte >> 2) & 31;
    return (byte & 0x80) == 0 || Varint(v, 5);
  }

 private:
  std::string_view bytes_;
  std::size_t at_ = 0;
};

Status Damaged(const std::string& what) {
  return Status::Internal("database: unreadable shard counts (" + what + ")");
}

}  // namespace

std::string EncodeShardCounts(const ShardCounts& counts) {
  std::string out;
  out.push_back(static_cast<char>(kCompactMarker));
  out.push_back(static_cast<char>(kCompactVersion));
  PutVarint(out, counts.evaluated);
  PutVarint(out, counts.rejected);
  PutVarint(out, counts.successes.size());
  const bool full_defined = counts.rejected <= counts.evaluated;
  const std::uint64_t full = counts.evaluated - counts.rejected;
  const std::vector<std::uint64_t>& s = counts.successes;
  for (std::size_t i = 0; i < s.size();) {
    const std::uint64_t v = s[i];
    const Kind kind = v == 0 ? kZeros : full_defined && v == full ? kFull : kLiteral;
    if (kind == kLiteral) {
      PutToken(out, kLiteral, v);
      ++i;
      continue;
    }
    std::size_t run = 1;
    while (i + run < s.size() && s[i + run] == v) ++run;
    PutToken(out, kind, run - 1);
    i += run;
  }
  return out;
}

std::string EncodeShardCountsLegacy(const ShardCounts& counts) {
  v1::ShardResponse message;
  message.mutable_successes()->Assign(counts.successes.begin(), counts.successes.end());
  message.set_evaluated(counts.evaluated);
  message.set_rejected(counts.rejected);
  return message.SerializeAsString();
}

Result<ShardCounts> DecodeShardCounts(std::string_view bytes, std::size_t max_counts) {
  ShardCounts counts;
  if (bytes.empty() || static_cast<unsigned char>(bytes[0]) != kCompactMarker) {
    v1::ShardResponse message;
    if (!message.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
      return Damaged("neither the compact nor the legacy layout");
    }
    if (static_cast<std::size_t>(message.successes_size()) > max_counts) {
      return Damaged(std::to_string(message.successes_size()) + " counts, more than " +
                     std::to_string(max_counts));
    }
    counts.successes.assign(message.successes().begin(), message.successes().end());
    counts.evaluated = message.evaluated();
    counts.rejected = message.rejected();
    return counts;
  }
  if (bytes.size() < 2 || static_cast<unsigned char>(bytes[1]) != kCompactVersion) {
    return Damaged("unknown compact layout version");
  }
  Reader in(bytes.substr(2));
  std::uint64_t n = 0;
  if (!in.Varint(&counts.evaluated) || !in.Varint(&counts.rejected) || !in.Varint(&n)) {
    return Damaged("truncated header");
  }
  if (n > max_counts) {
    return Damaged(std::to_string(n) + " counts, more than " + std::to_string(max_counts));
  }
  // At most one literal per byte: a damaged header cannot make this reserve more than the row
  // holds (runs, a few bytes for many counts, grow the vector as they are read).
  counts.successes.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(n, bytes.size())));
  while (counts.successes.size() < n) {
    unsigned kind = 0;
    std::uint64_t v = 0;
    if (!in.Token(&kind, &v)) return Damaged("truncated token");
    if (kind == kLiteral) {
      counts.successes.push_back(v);
      continue;
    }
    if (kind != kZeros && kind != kFull) return Damaged("reserved token kind 3");
    if (kind == kFull && counts.rejected > counts.evaluated) {
      return Damaged("a run of full counts with more rejected than evaluated");
    }
    if (v >= n - counts.successes.size()) return Damaged("a run past the end of the counts");
    const std::uint64_t value = kind == kZeros ? 0 : counts.evaluated - counts.rejected;
    counts.successes.insert(counts.successes.end(), v + 1, value);
  }
  if (!in.done()) return Damaged("trailing bytes");
  return counts;
}

}  // namespace tolgrasp::coordinator
