#include "core/first_contact.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace tolgrasp {

const char* ToString(FirstContact::Kind kind) {
  switch (kind) {
    case FirstContact::Kind::kNone: return "none";
    case FirstContact::Kind::kCornerOnEdge: return "corner-on-edge";
    case FirstContact::Kind::kVertexOnFace: return "vertex-on-face";
    case FirstContact::Kind::kFlush: return "flush";
  }
  return "unknown";
}

namespace {

// Flush test for edge (A, B) given in jaw coordinates (lat, along) once the first-contact
// travel tau is known: parallel within kFlushSlopeTol and overlapping the face [0, w] over a
// positive length. On success writes the overlap.
bool FlushOverlap(double lat_a, double along_a, double lat_b, double along_b, double tau,
                  double w, double* u_lo, double* u_hi) {
  const double dlat = lat_b - lat_a;
  const double dalong = along_b - along_a;
  // Cheap rejection of the common, clearly tilted edge without the square root: len <=
  // |dlat| + |dalong|, so this implies the exact test below fails (the factor 2 covers the
  // rounding of both sides many times over; a borderline edge falls through to the test).
  if (std::abs(dalong) > 2 * kFlushSlopeTol * (std::abs(dlat) + std::abs(dalong))) return false;
  const double len = std::sqrt(dlat * dlat + dalong * dalong);
  if (!(len > 0)) return false;
  if (std::abs(dalong) > kFlushSlopeTol * len) return false;
  // Both endpoints must lie on the contact line too (the edge might be parallel but behind).
  if (std::abs(along_a - tau) > kFlushSlopeTol * len ||
      std::abs(along_b - tau) > kFlushSlopeTol * len) {
    return false;
  }
  const double lo = std::max(0.0, std::min(lat_a, lat_b));
  const double hi = std::min(w, std::max(lat_a, lat_b));
  if (!(hi > lo)) return false;
  *u_lo = lo;
  *u_hi = hi;
  return true;
}

}  // namespace

FirstContact FindFirstContact(std::span<const Vec2> v_P, const Grasp& grasp, double width) {
  FirstContact out;
  const std::size_t n = v_P.size();
  if (n < 3 || !(width > 0)) return out;
  const Vec2 a_P = grasp.a_P;
  const Vec2 d_P = grasp.jaw_dir_P();
  const Vec2& p_P = grasp.p_P;
  const double w = width;

  // Best candidate so far. kind_code: 0 none, 1 vertex i, 2 edge i at corner u.
  double best_along = std::numeric_limits<double>::infinity();
  int best_code = 0;
  std::size_t best_index = 0;
  double best_u = 0;

  // Jaw coordinates of vertex k: lat = (v - p).d, along = (v - p).a, in plain scalars (this
  // loop is most of f_C's cost).
  const double dx = d_P.x(), dy = d_P.y(), ax = a_P.x(), ay = a_P.y();
  const double lat_p = p_P.dot(d_P), along_p = p_P.dot(a_P);
  // Most vertices lie outside the jaw's strip 0 <= lat <= w, and an edge with both ends on
  // the same side of the strip offers nothing (no vertex in the strip, no corner crossing:
  // both offset products are >= 0), so only lat is computed for every vertex and along only
  // for the edges that touch the strip.
  const auto lat_of = [&](std::size_t k) { return v_P[k].x() * dx + v_P[k].y() * dy - lat_p; };
  const auto along_of = [&](std::size_t k) {
    return v_P[k].x() * ax + v_P[k].y() * ay - along_p;
  };
  // Edge i from vertex i (lat0) to vertex i1 (lat1); along of vertex i is carried from the
  // previous edge when that one computed it.
  double lat0 = lat_of(0), along0 = 0;
  bool have_along0 = false;
  const auto visit_edge = [&](std::size_t i, std::size_t i1, double lat1) {
    if ((lat0 < 0 && lat1 < 0) || (lat0 > w && lat1 > w)) {
      lat0 = lat1;
      have_along0 = false;
      return;
    }
    if (!have_along0) along0 = along_of(i);
    const double along1 = along_of(i1);
    // Vertex i on the face (corners included).
    if (lat0 >= 0 && lat0 <= w && along0 < best_along) {
      best_along = along0;
      best_code = 1;
      best_index = i;
      best_u = lat0;
    }
    // Edge i under a jaw corner, strictly inside the edge: the endpoints lie strictly on
    // either side of the corner's line (a product of offsets < 0). A crossing's travel lies
    // between the endpoints' travels, so edges that cannot beat the best are skipped.
    if (std::min(along0, along1) < best_along) {
      if (lat0 * lat1 < 0) {
        const double along = along0 - lat0 * (along1 - along0) / (lat1 - lat0);
        if (along < best_along) {
          best_along = along;
          best_code = 2;
          best_index = i;
          best_u = 0;
        }
      }
      if ((lat0 - w) * (lat1 - w) < 0) {
        const double along = along0 + (w - lat0) * (along1 - along0) / (lat1 - lat0);
        if (along < best_along) {
          best_along = along;
          best_code = 2;
          best_index = i;
          best_u = w;
        }
      }
    }
    lat0 = lat1;
    along0 = along1;
    have_along0 = true;
  };
  const double lat_first = lat0;
  for (std::size_t i = 0; i + 1 < n; ++i) visit_edge(i, i + 1, lat_of(i + 1));
  visit_edge(n - 1, 0, lat_first);
  if (best_code == 0) return out;
  return ResolveFirstContact(v_P, grasp, width,
                             best_code == 1 ? FirstContactWinner::kVertex
                                            : FirstContactWinner::kEdgeCorner,
                             best_index, best_u, best_along);
}

FirstContact FindFirstContact(const BoundaryBoxes& boxes, const Grasp& grasp, double width) {
  const std::span<const Vec2> v_P = boxes.vertices();
  const std::size_t n = v_P.size();
  if (n < 3 || !(width > 0)) return FirstContact{};
  // Exactly the walk's set-up and per-vertex arithmetic.
  const Vec2 a_P = grasp.a_P;
  const Vec2 d_P = grasp.jaw_dir_P();
  const Vec2& p_P = grasp.p_P;
  const double w = width;
  const double dx = d_P.x(), dy = d_P.y(), ax = a_P.x(), ay = a_P.y();
  const double lat_p = p_P.dot(d_P), along_p = p_P.dot(a_P);
  const auto lat_of = [&](std::size_t k) { return v_P[k].x() * dx + v_P[k].y() * dy - lat_p; };
  const auto along_of = [&](std::size_t k) {
    return v_P[k].x() * ax + v_P[k].y() * ay - along_p;
  };
  // Best (along, walk position): vertex i at 3i, edge i's corner-0 crossing at 3i + 1, its
  // corner-w crossing at 3i + 2. The walk keeps the first minimum in that order.
  double best_along = std::numeric_limits<double>::infinity();
  std::size_t best_pos = std::numeric_limits<std::size_t>::max();
  std::size_t best_index = 0;
  double best_u = 0;
  bool hazard = false;
  const auto consider = [&](double along, std::size_t pos, std::size_t index, double u) {
    if (along < best_along || (along == best_along && pos < best_pos)) {
      best_along = along;
      best_pos = pos;
      best_index = index;
      best_u = u;
    }
  };
  const auto visit = [&](std::size_t chunk) {
    double lat1 = lat_of(boxes.first_edge(chunk));
    for (std::size_t i = boxes.first_edge(chunk); i < boxes.end_edge(chunk); ++i) {
      const std::size_t i1 = i + 1 == n ? 0 : i + 1;
      const double lat0 = lat1;
      lat1 = lat_of(i1);
      if ((lat0 < 0 && lat1 < 0) || (lat0 > w && lat1 > w)) continue;
      const double along0 = along_of(i), along1 = along_of(i1);
      if (lat0 >= 0 && lat0 <= w) consider(along0, 3 * i, i, lat0);
      // The walk skips an edge whose endpoints both lie at or above its best so far; that
      // changes its answer only if rounding puts a crossing below both endpoints (hazard:
      // then the walk itself answers).
      if (lat0 * lat1 < 0) {
        const double along = along0 - lat0 * (along1 - along0) / (lat1 - lat0);
        if (along < std::min(along0, along1)) hazard = true;
        consider(along, 3 * i + 1, i, 0);
      }
      if ((lat0 - w) * (lat1 - w) < 0) {
        const double along = along0 + (w - lat0) * (along1 - along0) / (lat1 - lat0);
        if (along < std::min(along0, along1)) hazard = true;
        consider(along, 3 * i + 2, i, w);
      }
    }
  };
  // A box is skipped when it misses the strip 0 <= lat <= w, or when all of it lies farther
  // than the best so far (strictly: an exact tie at a lower walk position must still be seen).
  // Margin: 1e-9 of the coordinates' scale, against the ~1e-16 relative rounding of the
  // walk's dot products.
  const double margin = 1e-9 * (boxes.scale() + std::abs(lat_p) + std::abs(along_p) + w);
  const auto skip = [&](const BoundaryBoxes::Box& box) {
    const double lat_c = box.centre(d_P) - lat_p, lat_e = box.extent(d_P);
    if (lat_c + lat_e < -margin || lat_c - lat_e > w + margin) return true;
    return box.centre(a_P) - box.extent(a_P) - along_p - margin > best_along;
  };
  // The chunk of the grasp's nominal contact edge first: the first contact is usually there
  // or near, and a good early best lets the others be skipped.
  const std::size_t start =
      grasp.edge >= 0 && static_cast<std::size_t>(grasp.edge) < n
          ? boxes.chunk_of_edge(static_cast<std::size_t>(grasp.edge))
          : boxes.chunks();
  if (start < boxes.chunks() && !skip(boxes.chunk_box(start))) visit(start);
  boxes.ForEachChunk(skip, [&](std::size_t chunk) {
    if (chunk != start) visit(chunk);
  });
  if (hazard) return FindFirstContact(v_P, grasp, width);
  if (best_pos == std::numeric_limits<std::size_t>::max()) return FirstContact{};
  return ResolveFirstContact(
      v_P, grasp, width,
      best_pos % 3 == 0 ? FirstContactWinner::kVertex : FirstContactWinner::kEdgeCorner,
      best_index, best_u, best_along);
}

FirstContact ResolveFirstContact(std::span<const Vec2> v_P, const Grasp& grasp, double width,
                                 FirstContactWinner winner, std::size_t best_index,
                                 double best_u, double best_along) {
  FirstContact out;
  const std::size_t n = v_P.size();
  const Vec2 a_P = grasp.a_P;
  const Vec2 d_P = grasp.jaw_dir_P();
  const Vec2& p_P = grasp.p_P;
  const double w = width;
  const int best_code = winner == FirstContactWinner::kVertex ? 1 : 2;
  const auto jaw_coords = [&](std::size_t k, double* lat, double* along) {
    const Vec2 rel = v_P[k >= n ? k - n : k] - p_P;
    *lat = rel.dot(d_P);
    *along = rel.dot(a_P);
  };
  // Flush check on the edge(s) through the contact: the contacted edge for a corner, both
  // neighbouring edges for a vertex.
  const std::size_t first_edge =
      best_code == 1 ? (best_index == 0 ? n - 1 : best_index - 1) : best_index;
  const int edges_to_check = best_code == 1 ? 2 : 1;
  for (int k = 0; k < edges_to_check; ++k) {
    std::size_t e = first_edge + static_cast<std::size_t>(k);
    if (e >= n) e -= n;
    double lat_a, along_a, lat_b, along_b, u_lo, u_hi;
    jaw_coords(e, &lat_a, &along_a);
    jaw_coords(e + 1, &lat_b, &along_b);
    if (FlushOverlap(lat_a, along_a, lat_b, along_b, best_along, w, &u_lo, &u_hi)) {
      out.kind = FirstContact::Kind::kFlush;
      out.edge = static_cast<int>(e);
      out.travel = best_along;
      out.u_lo = u_lo;
      out.u_hi = u_hi;
      out.u = 0.5 * (u_lo + u_hi);
      out.q_P = p_P + best_along * a_P + out.u * d_P;
      return out;
    }
  }

  out.travel = best_along;
  out.u = best_u;
  if (best_code == 1) {
    out.kind = FirstContact::Kind::kVertexOnFace;
    out.vertex = static_cast<int>(best_index);
    out.q_P = v_P[best_index];
  } else {
    out.kind = FirstContact::Kind::kCornerOnEdge;
    out.edge = static_cast<int>(best_index);
    out.q_P = p_P + best_along * a_P + best_u * d_P;
  }
  return out;
}

}  // namespace tolgrasp
