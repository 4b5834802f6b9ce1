// dxflib adapter: DL_CreationAdapter callbacks -> Drawing. Entity names in messages are
// "<TYPE> #<k> (handle <H>)" with k counting the model-space entities in file order from 1.
#include "import/dxf_reader.h"

#include <dl_creationadapter.h>
#include <dl_dxf.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include "import/arc.h"

namespace tolgrasp {
namespace {

// An extrusion (the entity's OCS normal) is "the drawing plane" when it is within this of
// (0, 0, +-1): DXF writes it with ~15 digits.
constexpr double kExtrusionTolerance = 1e-9;

// DXF polyline flags (group 70).
constexpr int kPolylineClosed = 1;
constexpr int kPolyline3dOrMesh = 8 | 16 | 64;

class Collector final : public DL_CreationAdapter {
 public:
  using DL_CreationAdapter::processCodeValuePair;
  using DL_CreationAdapter::setVariableInt;

  void processCodeValuePair(unsigned int code, const std::string& value) override {
    // dxflib delivers an entity (addLine, addPolyline, ...) when the next group 0 arrives, so
    // the entity being delivered is the one before the latest group 0.
    if (code == 0) {
      saw_section_ = saw_section_ || value == "SECTION";
      delivered_type_ = std::move(latest_type_);
      latest_type_ = value;
    }
  }
  void setVariableInt(const std::string& key, int value, int /*code*/) override {
    if (key == "$INSUNITS") drawing_.insunits = value;
  }
  void addLayer(const DL_LayerData& data) override { drawing_.layers.push_back(data.name); }
  void addBlock(const DL_BlockData&) override {
    FinishPolyline();
    in_block_ = true;
  }
  void endBlock() override {
    FinishPolyline();
    in_block_ = false;
  }

  void addLine(const DL_LineData& d) override {
    const std::optional<std::string> source = Begin("LINE");
    if (!source) return;
    // LINE coordinates are in the world frame already.
    Add(Vec2(d.x1, d.y1), Vec2(d.x2, d.y2), std::nullopt, *source);
  }
  void addArc(const DL_ArcData& d) override {
    const std::optional<std::string> source = Begin("ARC");
    if (!source) return;
    const std::optional<bool> mirrored = Plane("ARC");
    if (!mirrored) return;
    Arc arc = ArcFromDegrees(Vec2(d.cx, d.cy), d.radius, d.angle1, d.angle2);
    if (*mirrored) arc = Mirror(arc);
    Add(arc.Start(), arc.End(), arc, *source);
  }
  void addCircle(const DL_CircleData& d) override {
    const std::optional<std::string> source = Begin("CIRCLE");
    if (!source) return;
    const std::optional<bool> mirrored = Plane("CIRCLE");
    if (!mirrored) return;
    Arc arc{Vec2(*mirrored ? -d.cx : d.cx, d.cy), d.radius, 0.0, kFullTurn};
    Add(arc.Start(), arc.Start(), arc, *source);
  }
  void addPolyline(const DL_PolylineData& d) override {
    const std::string type = delivered_type_ == "LWPOLYLINE" ? "LWPOLYLINE" : "POLYLINE";
    const std::optional<std::string> source = Begin(type);
    if (!source) return;
    if ((d.flags & kPolyline3dOrMesh) != 0) {
      Skip(type, "3-D polyline or mesh");
      return;
    }
    const std::optional<bool> mirrored = Plane(type);
    if (!mirrored) return;
    polyline_ = Polyline{*source, (d.flags & kPolylineClosed) != 0, *mirrored, {}, {}};
    layer_of_polyline_ = getAttributes().getLayer();
  }
  void addVertex(const DL_VertexData& d) override {
    if (!polyline_) return;
    polyline_->points.emplace_back(polyline_->mirrored ? -d.x : d.x, d.y);
    polyline_->bulges.push_back(polyline_->mirrored ? -d.bulge : d.bulge);
  }
  void endSequence() override { FinishPolyline(); }

  void addEllipse(const DL_EllipseData&) override { Unsupported("ELLIPSE"); }
  void addSpline(const DL_SplineData&) override { Unsupported("SPLINE"); }
  void addInsert(const DL_InsertData&) override { Unsupported("INSERT"); }
  void addHatch(const DL_HatchData&) override { Unsupported("HATCH"); }

  bool saw_section() const { return saw_section_; }
  Drawing Take() {
    FinishPolyline();
    return std::move(drawing_);
  }

 private:
  struct Polyline {
    std::string source;
    bool closed = false;
    bool mirrored = false;
    std::vector<Vec2> points;
    std::vector<double> bulges;
  };

  // Starts a model-space entity: its message name, or nullopt when it is not imported.
  std::optional<std::string> Begin(const std::string& type) {
    FinishPolyline();
    if (in_block_) {
      Skip(type, "in a block definition");
      return std::nullopt;
    }
    if (getAttributes().isInPaperSpace()) {
      Skip(type, "in paper space");
      return std::nullopt;
    }
    ++entity_;
    std::string name = type + " #" + std::to_string(entity_);
    const int handle = getAttributes().getHandle();
    if (handle >= 0) {
      char hex[24];
      std::snprintf(hex, sizeof(hex), "%X", static_cast<unsigned>(handle));
      name += std::string(" (handle ") + hex + ")";
    }
    return name;
  }
  void Unsupported(const std::string& type) {
    if (Begin(type)) Skip(type, "not supported");
  }
  void Skip(const std::string& type, const std::string& reason) {
    drawing_.skipped.push_back({type, getAttributes().getLayer(), reason});
  }
  // The entity's plane: false for the drawing plane (extrusion +z), true for its mirror image
  // (-z: the OCS x axis is -x), nullopt (skipped) for a tilted plane.
  std::optional<bool> Plane(const std::string& type) {
    const double* n = getExtrusion()->getDirection();
    if (std::abs(n[0]) <= kExtrusionTolerance && std::abs(n[1]) <= kExtrusionTolerance) {
      if (std::abs(n[2] - 1.0) <= kExtrusionTolerance) return false;
      if (std::abs(n[2] + 1.0) <= kExtrusionTolerance) return true;
    }
    Skip(type, "not in the drawing plane (tilted extrusion)");
    return std::nullopt;
  }
  static Arc Mirror(Arc arc) {
    // (x, y) -> (-x, y): angle t -> pi - t, direction reversed.
    arc.center.x() = -arc.center.x();
    arc.start = kFullTurn / 2 - arc.start;
    arc.sweep = -arc.sweep;
    return arc;
  }
  void Add(const Vec2& a, const Vec2& b, std::optional<Arc> arc, const std::string& source) {
    drawing_.segments.push_back({a, b, std::move(arc), getAttributes().getLayer(), source});
  }
  void FinishPolyline() {
    if (!polyline_) return;
    Polyline p = std::move(*polyline_);
    polyline_.reset();
    const std::size_t n = p.points.size();
    const std::size_t edges = p.closed ? n : (n == 0 ? 0 : n - 1);
    for (std::size_t i = 0; i < edges; ++i) {
      const Vec2& a = p.points[i];
      const Vec2& b = p.points[(i + 1) % n];
      const std::string source = p.source + " segment " + std::to_string(i + 1);
      const double bulge = p.bulges[i];
      if (bulge != 0 && std::isfinite(bulge) && a != b) {
        const Arc arc = ArcFromBulge(a, b, bulge);
        drawing_.segments.push_back({a, b, arc, layer_of_polyline_, source});
      } else {
        drawing_.segments.push_back({a, b, std::nullopt, layer_of_polyline_, source});
      }
    }
  }

  Drawing drawing_;
  std::optional<Polyline> polyline_;
  std::string layer_of_polyline_;
  std::string latest_type_;     // value of the latest group 0
  std::string delivered_type_;  // the one before it
  bool in_block_ = false;
  bool saw_section_ = false;
  std::size_t entity_ = 0;
};

}  // namespace

std::string InsunitsName(int insunits) {
  switch (insunits) {
    case 1: return "in";
    case 2: return "ft";
    case 4: return "mm";
    case 5: return "cm";
    case 6: return "m";
    case 9: return "mil";
    case 13: return "um";
    case 14: return "dm";
    default: return "";
  }
}

Result<Drawing> ReadDxf(const std::string& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) {
    return Status::InvalidArgument(path + ": cannot read, got no such file");
  }
  if (std::filesystem::is_directory(status)) {
    return Status::InvalidArgument(path + ": cannot read, got a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(path + ": cannot read, got permission denied");
  char head[22] = {};
  in.read(head, sizeof(head) - 1);
  if (std::string(head).rfind("AutoCAD Binary DXF", 0) == 0) {
    return Status::InvalidArgument(path +
                                   ": not an ASCII DXF file (save it as ASCII DXF), got binary DXF");
  }
  in.close();
  Collector collector;
  DL_Dxf dxf;
  bool read = false;
  try {
    read = dxf.in(path, &collector);
  } catch (const std::exception& e) {
    return Status::InvalidArgument(path + ": not a readable DXF file, got " + e.what());
  }
  if (!read) return Status::InvalidArgument(path + ": cannot read, got an I/O error");
  if (!collector.saw_section()) {
    return Status::InvalidArgument(path + ": not a DXF file, got no DXF SECTION");
  }
  return collector.Take();
}

}  // namespace tolgrasp
