#include "sim/convex_pieces.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace tolgrasp::sim {
namespace {

double Scale2(std::span<const Vec2> v) {
  double s = 0;
  for (const Vec2& p : v) s = std::max(s, p.cwiseAbs().maxCoeff());
  return std::max(s * s, 1e-300);
}

// Point p strictly inside or on triangle (a, b, c), CCW.
bool InTriangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return Cross(b - a, p - a) >= 0 && Cross(c - b, p - b) >= 0 && Cross(a - c, p - c) >= 0;
}

using Piece = std::vector<int>;  // indices into the polygon, CCW

bool ConvexIndices(std::span<const Vec2> v, const Piece& piece, double tol) {
  const std::size_t n = piece.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = v[static_cast<std::size_t>(piece[i])];
    const Vec2& b = v[static_cast<std::size_t>(piece[(i + 1) % n])];
    const Vec2& c = v[static_cast<std::size_t>(piece[(i + 2) % n])];
    if (Cross(b - a, c - b) < -tol) return false;
  }
  return true;
}

}  // namespace

bool IsConvexCcw(std::span<const Vec2> v) {
  const double tol = 1e-12 * Scale2(v);
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (Cross(v[(i + 1) % n] - v[i], v[(i + 2) % n] - v[(i + 1) % n]) < -tol) return false;
  }
  return true;
}

std::vector<std::vector<Vec2>> ConvexPieces(std::span<const Vec2> v) {
  const std::size_t n = v.size();
  if (n < 3) throw std::invalid_argument("ConvexPieces: fewer than 3 vertices");
  if (IsConvexCcw(v)) return {std::vector<Vec2>(v.begin(), v.end())};
  const double tol = 1e-12 * Scale2(v);

  // Ear clipping. An ear at i: convex turn (prev, i, next) and no other remaining reflex
  // vertex inside or on the triangle.
  std::vector<int> ring(n);
  for (std::size_t i = 0; i < n; ++i) ring[i] = static_cast<int>(i);
  std::vector<Piece> pieces;
  auto at = [&](int i) -> const Vec2& { return v[static_cast<std::size_t>(i)]; };
  while (ring.size() > 3) {
    const std::size_t m = ring.size();
    bool clipped = false;
    for (std::size_t k = 0; k < m && !clipped; ++k) {
      const int ia = ring[(k + m - 1) % m], ib = ring[k], ic = ring[(k + 1) % m];
      if (Cross(at(ib) - at(ia), at(ic) - at(ib)) <= tol) continue;  // not strictly convex
      bool empty = true;
      for (std::size_t j = 0; j < m && empty; ++j) {
        const int ip = ring[j];
        if (ip == ia || ip == ib || ip == ic) continue;
        if (at(ip) == at(ia) || at(ip) == at(ib) || at(ip) == at(ic)) continue;
        if (InTriangle(at(ip), at(ia), at(ib), at(ic))) empty = false;
      }
      if (!empty) continue;
      pieces.push_back({ia, ib, ic});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    if (!clipped) {
      // Only collinear runs remain clip-free; take the flattest vertex as a degenerate ear is
      // not allowed, so clip the first convex-or-straight one (keeps the tiling exact).
      std::size_t best = 0;
      double best_cross = -1e300;
      for (std::size_t k = 0; k < m; ++k) {
        const double c = Cross(at(ring[k]) - at(ring[(k + m - 1) % m]),
                               at(ring[(k + 1) % m]) - at(ring[k]));
        if (c > best_cross) { best_cross = c; best = k; }
      }
      pieces.push_back({ring[(best + m - 1) % m], ring[best], ring[(best + 1) % m]});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(best));
    }
  }
  pieces.push_back({ring[0], ring[1], ring[2]});

  // Hertel-Mehlhorn: merge two pieces across a shared diagonal (a, b) when the union is convex.
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t p = 0; p < pieces.size() && !merged; ++p) {
      for (std::size_t q = p + 1; q < pieces.size() && !merged; ++q) {
        const Piece& A = pieces[p];
        const Piece& B = pieces[q];
        // A has edge (a -> b); B must have edge (b -> a).
        for (std::size_t i = 0; i < A.size() && !merged; ++i) {
          const int a = A[i], b = A[(i + 1) % A.size()];
          for (std::size_t j = 0; j < B.size(); ++j) {
            if (B[j] != b || B[(j + 1) % B.size()] != a) continue;
            // Union: A from b round to a, then B from a (exclusive) round to b (exclusive).
            Piece u;
            for (std::size_t k = 0; k < A.size(); ++k) u.push_back(A[(i + 1 + k) % A.size()]);
            for (std::size_t k = 2; k < B.size(); ++k) u.push_back(B[(j + k) % B.size()]);
            if (ConvexIndices(v, u, tol)) {
              pieces[p] = std::move(u);
              pieces.erase(pieces.begin() + static_cast<std::ptrdiff_t>(q));
              merged = true;
            }
            break;
          }
        }
      }
    }
  }

  std::vector<std::vector<Vec2>> out;
  out.reserve(pieces.size());
  for (const Piece& piece : pieces) {
    std::vector<Vec2> pts;
    for (int i : piece) pts.push_back(at(i));
    out.push_back(std::move(pts));
  }
  return out;
}

}  // namespace tolgrasp::sim
