#include "core/jaw_envelope.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace tolgrasp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool SameBits(const Vec2& a, const Vec2& b) {
  return std::bit_cast<std::uint64_t>(a.x()) == std::bit_cast<std::uint64_t>(b.x()) &&
         std::bit_cast<std::uint64_t>(a.y()) == std::bit_cast<std::uint64_t>(b.y());
}

}  // namespace

std::size_t JawEnvelope::BucketOf(double key) const {
  // Monotone non-decreasing in key (each operation rounds monotonically), which is all the
  // queries rely on: a key between two others lands in a bucket between theirs.
  const double t = (key - key_min_) * inv_bucket_width_;
  if (!(t > 0)) return 0;
  if (t >= static_cast<double>(buckets_)) return buckets_ - 1;
  return std::min(static_cast<std::size_t>(t), buckets_ - 1);
}

void JawEnvelope::Build(std::span<const Vec2> v_P, const Vec2& a_P) {
  v_P_ = v_P;
  a_P_ = a_P;
  const std::size_t n = v_P.size();
  key_.resize(n);
  along_.resize(n);
  // d0 = 1 * LeftPerp(a_P), the side +1 jaw direction, as Grasp::jaw_dir_P computes it.
  const double dx = -a_P.y(), dy = a_P.x(), ax = a_P.x(), ay = a_P.y();
  double key_min = kInf, key_max = -kInf;
  for (std::size_t i = 0; i < n; ++i) {
    // The same expressions as FindFirstContact's lat_of / along_of before "- lat_p".
    key_[i] = v_P[i].x() * dx + v_P[i].y() * dy;
    along_[i] = v_P[i].x() * ax + v_P[i].y() * ay;
    key_min = std::min(key_min, key_[i]);
    key_max = std::max(key_max, key_[i]);
  }
  buckets_ = std::max<std::size_t>(1, n / kVerticesPerBucket);
  groups_ = (buckets_ + kBucketsPerGroup - 1) / kBucketsPerGroup;
  key_min_ = key_min;
  const double span = key_max - key_min;
  inv_bucket_width_ = span > 0 ? static_cast<double>(buckets_) / span : 0.0;

  // Vertices by bucket (counting sort).
  scratch_.resize(n);
  vertex_start_.assign(buckets_ + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t b = BucketOf(key_[i]);
    scratch_[i] = static_cast<std::uint32_t>(b);
    ++vertex_start_[b + 1];
  }
  for (std::size_t b = 0; b < buckets_; ++b) vertex_start_[b + 1] += vertex_start_[b];
  bucket_vertex_.resize(n);
  edge_start_.assign(buckets_ + 1, 0);  // used as fill cursors first
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t b = scratch_[i];
    bucket_vertex_[vertex_start_[b] + edge_start_[b]++] = static_cast<std::uint32_t>(i);
  }
  // Summaries: buckets, then groups.
  const std::size_t summaries = buckets_ + groups_;
  sum_key_lo_.assign(summaries, kInf);
  sum_key_hi_.assign(summaries, -kInf);
  sum_along_min_.assign(summaries, kInf);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t b = scratch_[i];
    for (const std::size_t s : {b, buckets_ + b / kBucketsPerGroup}) {
      sum_key_lo_[s] = std::min(sum_key_lo_[s], key_[i]);
      sum_key_hi_[s] = std::max(sum_key_hi_[s], key_[i]);
      sum_along_min_[s] = std::min(sum_along_min_[s], along_[i]);
    }
  }

  // Edges by the buckets their key interval meets; long ones to their own list.
  std::fill(edge_start_.begin(), edge_start_.end(), 0);
  long_edges_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t i1 = i + 1 == n ? 0 : i + 1;
    const std::size_t lo = std::min(scratch_[i], scratch_[i1]);
    const std::size_t hi = std::max(scratch_[i], scratch_[i1]);
    if (hi - lo + 1 > kMaxEdgeSpan) {
      long_edges_.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    for (std::size_t b = lo; b <= hi; ++b) ++edge_start_[b + 1];
  }
  for (std::size_t b = 0; b < buckets_; ++b) edge_start_[b + 1] += edge_start_[b];
  bucket_edge_.resize(edge_start_[buckets_]);
  cursor_.assign(edge_start_.begin(), edge_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t i1 = i + 1 == n ? 0 : i + 1;
    const std::size_t lo = std::min(scratch_[i], scratch_[i1]);
    const std::size_t hi = std::max(scratch_[i], scratch_[i1]);
    if (hi - lo + 1 > kMaxEdgeSpan) continue;
    for (std::size_t b = lo; b <= hi; ++b) bucket_edge_[cursor_[b]++] = static_cast<std::uint32_t>(i);
  }
  sum_edge_along_min_.assign(summaries, kInf);
  for (std::size_t b = 0; b < buckets_; ++b) {
    double lowest = kInf;
    for (std::uint32_t k = edge_start_[b]; k < edge_start_[b + 1]; ++k) {
      const std::size_t i = bucket_edge_[k];
      lowest = std::min({lowest, along_[i], along_[i + 1 == n ? 0 : i + 1]});
    }
    sum_edge_along_min_[b] = lowest;
    double& group = sum_edge_along_min_[buckets_ + b / kBucketsPerGroup];
    group = std::min(group, lowest);
  }
}

JawEnvelope::Marked JawEnvelope::MarkNear(double key_lo, double key_hi, double along_max) const {
  const std::size_t n = v_P_.size();
  const std::size_t words = (n + 63) / 64;
  marked_vertices_.assign(words, 0);
  marked_edges_.assign(words, 0);
  const auto mark = [](std::vector<std::uint64_t>& bits, std::size_t i) {
    bits[i / 64] |= std::uint64_t{1} << (i % 64);
  };
  const std::size_t b_lo = BucketOf(key_lo), b_hi = BucketOf(key_hi);
  for (std::size_t b = b_lo; b <= b_hi;) {
    if (b % kBucketsPerGroup == 0 && b + kBucketsPerGroup - 1 <= b_hi) {
      const std::size_t g = buckets_ + b / kBucketsPerGroup;
      if (!(sum_along_min_[g] <= along_max) && !(sum_edge_along_min_[g] <= along_max)) {
        b += kBucketsPerGroup;
        continue;
      }
    }
    if (sum_along_min_[b] <= along_max) {
      for (std::uint32_t k = vertex_start_[b]; k < vertex_start_[b + 1]; ++k) {
        const std::size_t i = bucket_vertex_[k];
        if (key_[i] >= key_lo && key_[i] <= key_hi && along_[i] <= along_max) {
          mark(marked_vertices_, i);
        }
      }
    }
    if (sum_edge_along_min_[b] <= along_max) {
      for (std::uint32_t k = edge_start_[b]; k < edge_start_[b + 1]; ++k) {
        const std::size_t i = bucket_edge_[k];
        const std::size_t i1 = i + 1 == n ? 0 : i + 1;
        if (std::max(key_[i], key_[i1]) >= key_lo && std::min(key_[i], key_[i1]) <= key_hi &&
            std::min(along_[i], along_[i1]) <= along_max) {
          mark(marked_edges_, i);
        }
      }
    }
    ++b;
  }
  for (const std::uint32_t i : long_edges_) {
    const std::size_t i1 = i + 1 == n ? 0 : i + 1;
    if (std::max(key_[i], key_[i1]) >= key_lo && std::min(key_[i], key_[i1]) <= key_hi &&
        std::min(along_[i], along_[i1]) <= along_max) {
      mark(marked_edges_, i);
    }
  }
  return Marked{marked_vertices_, marked_edges_};
}

FirstContact JawEnvelope::FirstContactOf(const Grasp& grasp, double width) const {
  const std::size_t n = v_P_.size();
  if (n < 3 || !(width > 0)) return FirstContact{};
  if (!SameBits(grasp.a_P, a_P_) || (grasp.side != 1 && grasp.side != -1)) {
    return FindFirstContact(v_P_, grasp, width);
  }
  // Exactly FindFirstContact's set-up.
  const Vec2 a_P = grasp.a_P;
  const Vec2 d_P = grasp.jaw_dir_P();
  const Vec2& p_P = grasp.p_P;
  const double w = width;
  const double lat_p = p_P.dot(d_P), along_p = p_P.dot(a_P);
  const bool plus = grasp.side > 0;
  // Side -1: the walk's x * (-dx) + y * (-dy) is -key exactly, except that an exact zero
  // sum of two non-zero products is +0 there: recompute those (the sign reaches u).
  const double dx = d_P.x(), dy = d_P.y();
  const auto lat_of = [&](std::size_t k) {
    const double key = plus ? key_[k]
                       : key_[k] != 0 ? -key_[k]
                                      : v_P_[k].x() * dx + v_P_[k].y() * dy;
    return key - lat_p;
  };
  const auto along_of = [&](std::size_t k) { return along_[k] - along_p; };
  const auto in_strip = [&](double key) {
    const double lat = (plus ? key : -key) - lat_p;
    return lat >= 0 && lat <= w;
  };

  // Best (along, walk position): vertex i at 3i, edge i's corner-0 crossing at 3i + 1, its
  // corner-w crossing at 3i + 2 (the reference's visiting order; it keeps the first minimum).
  double best_along = kInf;
  std::size_t best_pos = std::numeric_limits<std::size_t>::max();
  std::size_t best_index = 0;
  double best_u = 0;
  const auto consider = [&](double along, std::size_t pos, std::size_t index, double u) {
    if (along < best_along || (along == best_along && pos < best_pos)) {
      best_along = along;
      best_pos = pos;
      best_index = index;
      best_u = u;
    }
  };
  const auto scan_bucket = [&](std::size_t b) {
    for (std::uint32_t k = vertex_start_[b]; k < vertex_start_[b + 1]; ++k) {
      const std::size_t i = bucket_vertex_[k];
      const double lat = lat_of(i);
      if (lat >= 0 && lat <= w) consider(along_of(i), 3 * i, i, lat);
    }
  };

  // Vertices in the strip. The strip's key interval, widened by a margin far above the
  // rounding of lat_p + w (1e-16 relative) so that no bucket holding a strip vertex is missed.
  const double margin = 1e-9 * (std::abs(lat_p) + w);
  const double key_lo = plus ? lat_p - margin : -lat_p - w - margin;
  const double key_hi = plus ? lat_p + w + margin : -lat_p + margin;
  const std::size_t b_lo = BucketOf(key_lo), b_hi = BucketOf(key_hi);
  // Summaries (groups or buckets) wholly inside the strip: their smallest along is exact
  // (x - along_p rounds monotonically); the first one attaining the minimum, and whether
  // another ties with it.
  double full_min = kInf;
  std::size_t full_unit = 0;
  bool full_tie = false;
  const auto offer_full = [&](std::size_t s) {
    const double along = sum_along_min_[s] - along_p;
    if (along < full_min) {
      full_min = along;
      full_unit = s;
      full_tie = false;
    } else if (along == full_min) {
      full_tie = true;
    }
  };
  const auto is_full = [&](std::size_t s) {
    return sum_key_lo_[s] <= sum_key_hi_[s] && in_strip(sum_key_lo_[s]) &&
           in_strip(sum_key_hi_[s]);
  };
  for (std::size_t b = b_lo; b <= b_hi;) {
    if (b % kBucketsPerGroup == 0 && b + kBucketsPerGroup - 1 <= b_hi) {
      const std::size_t g = buckets_ + b / kBucketsPerGroup;
      if (!(sum_key_lo_[g] <= sum_key_hi_[g])) {
        b += kBucketsPerGroup;
        continue;
      }
      if (is_full(g)) {
        offer_full(g);
        b += kBucketsPerGroup;
        continue;
      }
    }
    if (vertex_start_[b] != vertex_start_[b + 1]) {
      if (is_full(b)) {
        offer_full(b);
      } else {
        scan_bucket(b);  // cut by a strip end: the reference's own test per vertex
      }
    }
    ++b;
  }
  // Scan the full summaries attaining the minimum (a group: only its buckets attaining it),
  // so that exact ties go to the lowest vertex index as in the walk.
  const auto scan_full = [&](std::size_t s) {
    if (s < buckets_) return scan_bucket(s);
    const std::size_t first = (s - buckets_) * kBucketsPerGroup;
    const std::size_t last = std::min(first + kBucketsPerGroup, buckets_);
    for (std::size_t b = first; b < last; ++b) {
      if (vertex_start_[b] != vertex_start_[b + 1] && sum_along_min_[b] - along_p == full_min) {
        scan_bucket(b);
      }
    }
  };
  if (full_min < kInf) {
    if (!full_tie) {
      scan_full(full_unit);
    } else {
      for (std::size_t b = b_lo; b <= b_hi;) {
        if (b % kBucketsPerGroup == 0 && b + kBucketsPerGroup - 1 <= b_hi) {
          const std::size_t g = buckets_ + b / kBucketsPerGroup;
          if (!(sum_key_lo_[g] <= sum_key_hi_[g])) {
            b += kBucketsPerGroup;
            continue;
          }
          if (is_full(g)) {
            if (sum_along_min_[g] - along_p == full_min) scan_full(g);
            b += kBucketsPerGroup;
            continue;
          }
        }
        if (vertex_start_[b] != vertex_start_[b + 1] && is_full(b) &&
            sum_along_min_[b] - along_p == full_min) {
          scan_bucket(b);
        }
        ++b;
      }
    }
  }

  // Corner crossings. An edge with lat strictly on either side of a corner's line has its
  // key interval around that line's key (for the w line: around fl(lat_p + w), see the
  // header), so it is registered in that key's bucket or in the long list.
  bool hazard = false;
  const auto test_edge = [&](std::size_t i, bool corner_w) {
    const std::size_t i1 = i + 1 == n ? 0 : i + 1;
    const double lat0 = lat_of(i), lat1 = lat_of(i1);
    if (!corner_w) {
      if (lat0 * lat1 < 0) {
        const double along0 = along_of(i), along1 = along_of(i1);
        const double along = along0 - lat0 * (along1 - along0) / (lat1 - lat0);
        if (along < std::min(along0, along1)) hazard = true;
        consider(along, 3 * i + 1, i, 0);
      }
    } else if ((lat0 - w) * (lat1 - w) < 0) {
      const double along0 = along_of(i), along1 = along_of(i1);
      const double along = along0 + (w - lat0) * (along1 - along0) / (lat1 - lat0);
      if (along < std::min(along0, along1)) hazard = true;
      consider(along, 3 * i + 2, i, w);
    }
  };
  const double line_w = lat_p + w;
  const std::size_t b_line[2] = {BucketOf(plus ? lat_p : -lat_p),
                                 BucketOf(plus ? line_w : -line_w)};
  for (int corner = 0; corner < 2; ++corner) {
    const std::size_t b = b_line[corner];
    for (std::uint32_t k = edge_start_[b]; k < edge_start_[b + 1]; ++k) {
      test_edge(bucket_edge_[k], corner == 1);
    }
    for (const std::uint32_t e : long_edges_) test_edge(e, corner == 1);
  }
  if (hazard) {
    ++fallbacks_;
    return FindFirstContact(v_P_, grasp, width);
  }
  if (best_pos == std::numeric_limits<std::size_t>::max()) return FirstContact{};
  return ResolveFirstContact(
      v_P_, grasp, width,
      best_pos % 3 == 0 ? FirstContactWinner::kVertex : FirstContactWinner::kEdgeCorner,
      best_index, best_u, best_along);
}

}  // namespace tolgrasp
