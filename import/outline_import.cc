#include "import/outline_import.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "core/format.h"
#include "core/polygon.h"
#include "import/arc.h"
#include "import/containment.h"
#include "import/loops.h"

namespace tolgrasp {
namespace {

// Guards memory before the vertex limit applies: the points of every loop together.
constexpr std::size_t kMaxTotalPoints = 10'000'000;

std::string Prefixed(std::string_view file, std::string_view message) {
  return std::string(file) + ": " + std::string(message);
}

DrawingSegment Scaled(DrawingSegment s, double scale) {
  s.a *= scale;
  s.b *= scale;
  if (s.arc) {
    s.arc->center *= scale;
    s.arc->radius *= scale;
  }
  return s;
}

std::string LayerList(const Drawing& drawing) {
  std::vector<std::string> names = drawing.layers;
  for (const DrawingSegment& s : drawing.segments) {
    if (std::find(names.begin(), names.end(), s.layer) == names.end()) names.push_back(s.layer);
  }
  std::string list;
  for (const std::string& name : names) list += (list.empty() ? "" : ", ") + name;
  return list.empty() ? "none" : list;
}

std::string SkippedSummary(const Drawing& drawing, const std::string& layer) {
  std::map<std::string, std::size_t> counts;
  for (const SkippedEntity& e : drawing.skipped) {
    if (layer.empty() || e.layer == layer) ++counts[e.type + " (" + e.reason + ")"];
  }
  std::string text;
  for (const auto& [what, count] : counts) {
    text += (text.empty() ? "" : ", ") + std::to_string(count) + " " + what;
  }
  return text;
}

// A loop's chord polygon, and for every point the segment whose edge starts there.
struct LoopPolygon {
  std::vector<Vec2> points;
  std::vector<std::size_t> segment_of_point;
};

}  // namespace

Result<ImportedOutline> ImportOutline(const Drawing& drawing, const OutlineImportOptions& options,
                                      std::string_view file) {
  if (!(options.scale > 0) || !std::isfinite(options.scale)) {
    return Status::InvalidArgument(
        Prefixed(file, "unit scale must be finite and > 0, got " + FormatDouble(options.scale)));
  }
  std::vector<DrawingSegment> segments;
  for (const DrawingSegment& s : drawing.segments) {
    if (options.layer.empty() || s.layer == options.layer) {
      segments.push_back(Scaled(s, options.scale));
    }
  }
  if (segments.empty()) {
    const std::string skipped = SkippedSummary(drawing, options.layer);
    const std::string tail = skipped.empty() ? "" : "; skipped: " + skipped;
    if (!options.layer.empty()) {
      const bool known = std::find(drawing.layers.begin(), drawing.layers.end(),
                                   options.layer) != drawing.layers.end();
      return Status::InvalidArgument(Prefixed(
          file, std::string("--layer: ") +
                    (known ? "the layer has no LINE, ARC, CIRCLE, LWPOLYLINE or POLYLINE"
                           : "no such layer") +
                    " (layers: " + LayerList(drawing) + tail + "), got " + options.layer));
    }
    return Status::InvalidArgument(Prefixed(
        file, "no outline: the drawing has no LINE, ARC, CIRCLE, LWPOLYLINE or POLYLINE in "
              "model space" + tail + ", got 0 segments"));
  }
  for (const DrawingSegment& s : segments) {
    const bool finite = s.a.allFinite() && s.b.allFinite() &&
                        (!s.arc || (s.arc->center.allFinite() && std::isfinite(s.arc->radius) &&
                                    std::isfinite(s.arc->sweep)));
    if (!finite) {
      return Status::InvalidArgument(Prefixed(file, s.source + ": coordinates not finite, got " +
                                                        FormatPoint(s.a) + " to " +
                                                        FormatPoint(s.b)));
    }
    if (s.arc && !(s.arc->radius > 0)) {
      return Status::InvalidArgument(Prefixed(
          file, s.source + ": radius must be > 0, got " + FormatDouble(s.arc->radius)));
    }
  }
  // Size of the selected geometry.
  Vec2 lo = segments[0].a, hi = segments[0].a;
  for (const DrawingSegment& s : segments) {
    Vec2 s_lo = s.a.cwiseMin(s.b), s_hi = s.a.cwiseMax(s.b);
    if (s.arc) ArcBounds(*s.arc, &s_lo, &s_hi);
    lo = lo.cwiseMin(s_lo);
    hi = hi.cwiseMax(s_hi);
  }
  ImportedOutline out;
  out.size = (hi - lo).norm();
  out.chord_tolerance = options.chord_tolerance.value_or(kDefaultRelativeChordTolerance * out.size);
  out.join_tolerance = options.join_tolerance.value_or(kDefaultRelativeJoinTolerance * out.size);
  if (!(out.chord_tolerance > 0) || !std::isfinite(out.chord_tolerance)) {
    return Status::InvalidArgument(Prefixed(
        file, "--chord-tolerance: must be finite and > 0 (part units), got " +
                  FormatDouble(out.chord_tolerance)));
  }
  if (!(out.join_tolerance >= 0) || !std::isfinite(out.join_tolerance)) {
    return Status::InvalidArgument(Prefixed(
        file, "--join-tolerance: must be finite and >= 0 (part units), got " +
                  FormatDouble(out.join_tolerance)));
  }

  Result<std::vector<Loop>> loops = AssembleLoops(segments, out.join_tolerance);
  if (!loops.ok()) {
    const std::string skipped = SkippedSummary(drawing, options.layer);
    return Status::InvalidArgument(Prefixed(
        file, loops.status().message() +
                  (skipped.empty() ? "" : " (not imported: " + skipped + ")")));
  }

  // Discretise every loop.
  std::vector<LoopPolygon> polygons;
  std::size_t total_points = 0;
  for (const Loop& loop : *loops) {
    LoopPolygon polygon;
    for (const LoopEdge& edge : loop) {
      const DrawingSegment& s = segments[edge.segment];
      polygon.points.push_back(edge.from);
      polygon.segment_of_point.push_back(edge.segment);
      if (!s.arc) continue;
      Result<std::size_t> chords = ArcChordCount(*s.arc, out.chord_tolerance);
      if (!chords.ok()) {
        return Status::InvalidArgument(
            Prefixed(file, s.source + ": --" + chords.status().message()));
      }
      total_points += *chords;
      if (total_points > kMaxTotalPoints) {
        return Status::ResourceExhausted(Prefixed(
            file, "--chord-tolerance: the drawing's arcs need more than " +
                      std::to_string(kMaxTotalPoints) + " points in all, got " +
                      FormatDouble(out.chord_tolerance)));
      }
      std::vector<Vec2> interior = ArcInteriorPoints(*s.arc, *chords);
      if (edge.reversed) std::reverse(interior.begin(), interior.end());
      for (const Vec2& p : interior) {
        polygon.points.push_back(p);
        polygon.segment_of_point.push_back(edge.segment);
      }
    }
    total_points += loop.size();
    polygons.push_back(std::move(polygon));
  }

  // Simple loops only; then areas.
  std::vector<ImportedLoop> imported;
  for (std::size_t l = 0; l < polygons.size(); ++l) {
    LoopPolygon& polygon = polygons[l];
    const std::string& source = segments[(*loops)[l].front().segment].source;
    if (polygon.points.size() < 3) {
      return Status::InvalidArgument(Prefixed(
          file, "degenerate loop: the loop of " + source + " has fewer than 3 points, got " +
                    std::to_string(polygon.points.size())));
    }
    const SimplicityDefect defect = FindSimplicityDefect(polygon.points);
    if (defect.kind != SimplicityDefect::Kind::kNone) {
      const std::size_t n = polygon.points.size();
      const std::string& a = segments[polygon.segment_of_point[defect.edge_a]].source;
      const std::string& b = segments[polygon.segment_of_point[defect.edge_b]].source;
      std::string what;
      switch (defect.kind) {
        case SimplicityDefect::Kind::kCross:
          what = a + " touches or crosses " + b + " near " +
                 FormatPoint(polygon.points[defect.edge_b]);
          break;
        case SimplicityDefect::Kind::kOverlap:
          what = b + " folds back over " + a + " at " +
                 FormatPoint(polygon.points[defect.edge_b]);
          break;
        default:
          what = a + " has a zero-length edge at " +
                 FormatPoint(polygon.points[defect.edge_a % n]);
          break;
      }
      return Status::InvalidArgument(
          Prefixed(file, "self-intersecting loop (the loop of " + source + "), got " + what));
    }
    ImportedLoop loop;
    // The entity, without a polyline's " segment j".
    loop.source = source.substr(0, source.find(" segment "));
    loop.segments = (*loops)[l].size();
    for (const LoopEdge& e : (*loops)[l]) loop.arcs += segments[e.segment].arc ? 1u : 0u;
    loop.area = SignedArea(polygon.points);
    loop.vertices = std::move(polygon.points);
    if (loop.area < 0) {
      std::reverse(loop.vertices.begin(), loop.vertices.end());
      loop.area = -loop.area;
    }
    imported.push_back(std::move(loop));
  }

  // The outer boundary: the largest loop by area (the first of equals).
  std::size_t outer = 0;
  for (std::size_t l = 1; l < imported.size(); ++l) {
    if (imported[l].area > imported[outer].area) outer = l;
  }
  for (std::size_t l = 0; l < imported.size(); ++l) {
    if (l == outer) continue;
    std::size_t inside = 0, outside = 0;
    for (const Vec2& p : imported[l].vertices) {
      const Containment c = Locate(imported[outer].vertices, p);
      inside += c == Containment::kInside ? 1 : 0;
      outside += c == Containment::kOutside ? 1 : 0;
    }
    const std::string what = "the loop of " + imported[l].source + " (area " +
                             FormatDouble(imported[l].area) + ")";
    if (inside == imported[l].vertices.size()) continue;
    if (outside == imported[l].vertices.size()) {
      return Status::InvalidArgument(Prefixed(
          file, "several outer loops: " + what + " lies outside the largest, the loop of " +
                    imported[outer].source + " (area " + FormatDouble(imported[outer].area) +
                    "); a part file is one outline (pick it with --layer or split the "
                    "drawing), got " + std::to_string(imported.size()) + " loops"));
    }
    return Status::InvalidArgument(Prefixed(
        file, what + " touches or crosses the outer boundary, the loop of " +
                  imported[outer].source + ", got " + std::to_string(outside) + " of its " +
                  std::to_string(imported[l].vertices.size()) + " points outside"));
  }
  if (imported[outer].vertices.size() > options.max_vertices) {
    return Status::ResourceExhausted(Prefixed(
        file, "--chord-tolerance: the outer boundary needs " +
                  std::to_string(imported[outer].vertices.size()) +
                  " vertices, more than the part limit of " +
                  std::to_string(options.max_vertices) + " (raise the chord tolerance), got " +
                  FormatDouble(out.chord_tolerance)));
  }
  out.outer = std::move(imported[outer]);
  for (std::size_t l = 0; l < imported.size(); ++l) {
    if (l != outer) out.holes.push_back(std::move(imported[l]));
  }
  return out;
}

}  // namespace tolgrasp
