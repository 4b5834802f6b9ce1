// DXF import end to end through the library: drawings written by ezdxf (Debian's
// python3-ezdxf, tests/import/make_dxf_fixtures.py, run at test time) -> import/dxf_reader
// (dxflib) -> import/outline_import. Vertices, areas and arc points are checked on paper
// against the fixtures' exact geometry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "core/polygon.h"
#include "import/dxf_reader.h"
#include "import/outline_import.h"

namespace tolgrasp {
namespace {

constexpr double kPi = std::numbers::pi;

class DxfImportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("tolgrasp_dxf_fixtures_" + std::to_string(getpid())));
    const std::string command = std::string(TOLGRASP_PYTHON) + " " + TOLGRASP_SOURCE_DIR +
                                "/tests/import/make_dxf_fixtures.py " + dir_->string();
    generated_ = std::system(command.c_str()) == 0;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  void SetUp() override {
    ASSERT_TRUE(generated_) << "tests/import/make_dxf_fixtures.py failed: is python3-ezdxf "
                               "installed (scripts/setup)?";
  }
  static std::string Fixture(const std::string& name) { return (*dir_ / name).string(); }

  static ImportedOutline Import(const std::string& name, OutlineImportOptions options = {}) {
    Result<Drawing> drawing = ReadDxf(Fixture(name));
    EXPECT_TRUE(drawing.ok()) << drawing.status().message();
    if (!drawing.ok()) return {};
    Result<ImportedOutline> outline = ImportOutline(*drawing, options, name);
    EXPECT_TRUE(outline.ok()) << outline.status().message();
    return outline.ok() ? *outline : ImportedOutline{};
  }
  static std::string ImportError(const std::string& name, OutlineImportOptions options = {}) {
    Result<Drawing> drawing = ReadDxf(Fixture(name));
    if (!drawing.ok()) return drawing.status().message();
    Result<ImportedOutline> outline = ImportOutline(*drawing, options, name);
    EXPECT_FALSE(outline.ok()) << name << " imported";
    return outline.ok() ? "" : outline.status().message();
  }

  static std::filesystem::path* dir_;
  static bool generated_;
};
std::filesystem::path* DxfImportTest::dir_ = nullptr;
bool DxfImportTest::generated_ = false;

// Every vertex of `outline` within `distance` of one of `expected`, and vice versa.
void ExpectSameVertices(const std::vector<Vec2>& outline, const std::vector<Vec2>& expected,
                        double distance) {
  ASSERT_EQ(outline.size(), expected.size());
  for (const Vec2& e : expected) {
    double best = INFINITY;
    for (const Vec2& v : outline) best = std::min(best, (v - e).norm());
    EXPECT_LE(best, distance) << "(" << e.x() << ", " << e.y() << ") missing";
  }
}

TEST_F(DxfImportTest, RectangleFromLwpolyline) {
  Result<Drawing> drawing = ReadDxf(Fixture("rectangle.dxf"));
  ASSERT_TRUE(drawing.ok());
  EXPECT_EQ(drawing->insunits, 4);
  EXPECT_EQ(InsunitsName(drawing->insunits), "mm");
  const ImportedOutline o = Import("rectangle.dxf");
  ExpectSameVertices(o.outer.vertices, {{0, 0}, {100, 0}, {100, 40}, {0, 40}}, 0);
  EXPECT_DOUBLE_EQ(o.outer.area, 4000);
  EXPECT_GT(SignedArea(o.outer.vertices), 0);  // counter-clockwise
  EXPECT_TRUE(o.holes.empty());
  // Default tolerances relative to the diagonal sqrt(100^2 + 40^2).
  EXPECT_DOUBLE_EQ(o.chord_tolerance, 1e-4 * std::hypot(100, 40));
  EXPECT_DOUBLE_EQ(o.join_tolerance, 1e-5 * std::hypot(100, 40));
  EXPECT_NE(o.outer.source.find("LWPOLYLINE #1"), std::string::npos) << o.outer.source;
}

TEST_F(DxfImportTest, PolylinesRepeatingTheirFirstPoint) {
  for (const char* name : {"closed_twice.dxf", "closed_by_point.dxf"}) {
    const ImportedOutline o = Import(name);
    ExpectSameVertices(o.outer.vertices, {{0, 0}, {30, 0}, {30, 10}, {0, 10}}, 0);
    EXPECT_DOUBLE_EQ(o.outer.area, 300) << name;
  }
}

TEST_F(DxfImportTest, LBracketFromShuffledLineChain) {
  const ImportedOutline o = Import("l_bracket_lines.dxf");
  ExpectSameVertices(o.outer.vertices, {{0, 0}, {80, 0}, {80, 12}, {12, 12}, {12, 60}, {0, 60}},
                     1e-7 + 1e-12);
  EXPECT_NEAR(o.outer.area, 80 * 12 + 12 * 48, 1e-4);
  EXPECT_EQ(o.outer.segments, 6u);
  EXPECT_EQ(o.outer.arcs, 0u);
}

TEST_F(DxfImportTest, BulgeRoundedCornerOnTheCircleWithinTheChordTolerance) {
  for (double t : {0.1, 0.01, 0.001}) {
    OutlineImportOptions options;
    options.chord_tolerance = t;
    const ImportedOutline o = Import("rounded_plate.dxf", options);
    const Vec2 centre(70, 40);
    const double r = 10;
    // Arc points: the vertices strictly inside the corner's quadrant.
    std::size_t on_arc = 0;
    double worst_sagitta = 0;
    for (std::size_t i = 0; i < o.outer.vertices.size(); ++i) {
      const Vec2& v = o.outer.vertices[i];
      if (v.x() >= 70 && v.y() >= 40) {
        EXPECT_NEAR((v - centre).norm(), r, 1e-12);
        ++on_arc;
        const Vec2& next = o.outer.vertices[(i + 1) % o.outer.vertices.size()];
        if (next.x() >= 70 && next.y() >= 40) {
          // Sagitta of this chord: r minus the distance from the centre to its midpoint.
          worst_sagitta = std::max(worst_sagitta, r - (0.5 * (v + next) - centre).norm());
        }
      }
    }
    // The 90-degree arc needs ceil(90 deg / (4 asin(sqrt(t / 2r)))) chords.
    const double chords = std::ceil((kPi / 2) / (4 * std::asin(std::sqrt(t / (2 * r)))));
    EXPECT_EQ(on_arc, static_cast<std::size_t>(chords) + 1) << t;
    EXPECT_EQ(o.outer.vertices.size(), 4 + static_cast<std::size_t>(chords)) << t;
    EXPECT_LE(worst_sagitta, t);
    EXPECT_GT(worst_sagitta, 0.25 * t);  // not needlessly fine
    // Area: exact minus the chord segments, each < (2/3) sagitta * chord.
    const double exact = 80 * 50 - (1 - kPi / 4) * r * r;
    EXPECT_LT(o.outer.area, exact);
    EXPECT_LE(exact - o.outer.area, t * (kPi / 2) * r) << t;
  }
}

TEST_F(DxfImportTest, PlateWithHolesReportsThemAndKeepsTheOuterBoundary) {
  OutlineImportOptions options;
  options.layer = "CUT";
  options.chord_tolerance = 0.01;
  const ImportedOutline o = Import("plate_with_holes.dxf", options);
  ExpectSameVertices(o.outer.vertices, {{0, 0}, {60, 0}, {60, 40}, {0, 40}}, 0);
  ASSERT_EQ(o.holes.size(), 2u);
  // The CIRCLE r = 8: all points on it, area within chord tolerance * circumference.
  const ImportedLoop& circle = o.holes[0];
  EXPECT_NE(circle.source.find("CIRCLE"), std::string::npos) << circle.source;
  for (const Vec2& v : circle.vertices) EXPECT_NEAR((v - Vec2(20, 20)).norm(), 8, 1e-12);
  EXPECT_NEAR(circle.area, kPi * 64, 0.01 * 2 * kPi * 8);
  // The slot: 2 ARCs and 2 LINEs, area 10 * 8 + pi 4^2.
  const ImportedLoop& slot = o.holes[1];
  EXPECT_EQ(slot.segments, 4u);
  EXPECT_EQ(slot.arcs, 2u);
  EXPECT_NEAR(slot.area, 80 + kPi * 16, 0.01 * 2 * kPi * 4);
  // Without --layer the NOTES layer's stray LINE is an open chain.
  EXPECT_NE(ImportError("plate_with_holes.dxf").find("open outline: LINE"), std::string::npos);
}

TEST_F(DxfImportTest, StadiumFromArcEntitiesIncludingAMirroredOne) {
  OutlineImportOptions options;
  options.chord_tolerance = 0.005;
  const ImportedOutline o = Import("stadium.dxf", options);
  std::size_t right = 0, left = 0;
  for (const Vec2& v : o.outer.vertices) {
    if (v.x() > 50 + 1e-9) {
      EXPECT_NEAR((v - Vec2(50, 10)).norm(), 10, 1e-12);  // the mirrored-OCS arc, at +x
      ++right;
    }
    if (v.x() < -1e-9) {
      EXPECT_NEAR((v - Vec2(0, 10)).norm(), 10, 1e-12);
      ++left;
    }
    EXPECT_GE(v.y(), -1e-9);
    EXPECT_LE(v.y(), 20 + 1e-9);
  }
  EXPECT_GT(right, 10u);
  EXPECT_EQ(right, left);
  const double exact = 50 * 20 + kPi * 100;
  EXPECT_LT(o.outer.area, exact);
  EXPECT_LE(exact - o.outer.area, 0.005 * 2 * kPi * 10);
}

TEST_F(DxfImportTest, DiscWithTheDefaultChordTolerance) {
  const ImportedOutline o = Import("disc.dxf");
  // Diagonal of the disc's box 50 sqrt 2; T = 1e-4 of it.
  const double t = 1e-4 * 50 * std::sqrt(2.0);
  EXPECT_DOUBLE_EQ(o.chord_tolerance, t);
  const double chords = std::ceil(2 * kPi / (4 * std::asin(std::sqrt(t / 50))));
  EXPECT_EQ(o.outer.vertices.size(), static_cast<std::size_t>(chords));
  for (const Vec2& v : o.outer.vertices) EXPECT_NEAR((v - Vec2(5, -3)).norm(), 25, 1e-12);
  EXPECT_NEAR(o.outer.area, kPi * 625, t * 2 * kPi * 25);
}

TEST_F(DxfImportTest, ErrorsNameWhatAndWhere) {
  EXPECT_EQ(ImportError("open_chain.dxf").rfind("open_chain.dxf: open outline: LINE #1", 0), 0u)
      << ImportError("open_chain.dxf");
  const std::string two = ImportError("two_loops.dxf");
  EXPECT_EQ(two.rfind("two_loops.dxf: several outer loops: the loop of LWPOLYLINE #2", 0), 0u)
      << two;
  const std::string bowtie = ImportError("bowtie.dxf");
  EXPECT_EQ(bowtie.rfind("bowtie.dxf: self-intersecting loop (the loop of LWPOLYLINE #1", 0), 0u)
      << bowtie;
  OutlineImportOptions layer;
  layer.layer = "NOPE";
  const std::string unknown = ImportError("plate_with_holes.dxf", layer);
  EXPECT_EQ(unknown.rfind("plate_with_holes.dxf: --layer: no such layer (layers: 0, Defpoints, "
                          "CUT, NOTES, EMPTY)",
                          0),
            0u)
      << unknown;
  EXPECT_NE(unknown.find(", got NOPE"), std::string::npos) << unknown;
  layer.layer = "EMPTY";
  EXPECT_NE(ImportError("plate_with_holes.dxf", layer)
                .find("--layer: the layer has no LINE, ARC, CIRCLE, LWPOLYLINE or POLYLINE"),
            std::string::npos);
  OutlineImportOptions tight;
  tight.chord_tolerance = 1e-9;
  tight.max_vertices = 4096;
  EXPECT_NE(ImportError("disc.dxf", tight).find("--chord-tolerance: the outer boundary needs"),
            std::string::npos);
}

TEST_F(DxfImportTest, UnreadableFiles) {
  Result<Drawing> missing = ReadDxf(Fixture("nope.dxf"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(), Fixture("nope.dxf") + ": cannot read, got no such file");
  const std::string garbage = Fixture("garbage.dxf");
  std::ofstream(garbage) << "this is not a drawing\n";
  Result<Drawing> text = ReadDxf(garbage);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.status().message().rfind(garbage + ": not a DXF file", 0), 0u)
      << text.status().message();
  const std::string binary = Fixture("binary.dxf");
  std::ofstream(binary) << "AutoCAD Binary DXF\r\n\x1a";
  Result<Drawing> bin = ReadDxf(binary);
  ASSERT_FALSE(bin.ok());
  EXPECT_NE(bin.status().message().find("not an ASCII DXF file"), std::string::npos);
}

TEST_F(DxfImportTest, ScaleConvertsUnits) {
  OutlineImportOptions options;
  options.scale = 25.4;  // inches -> mm
  const ImportedOutline o = Import("inches.dxf", options);
  ExpectSameVertices(o.outer.vertices, {{0, 0}, {101.6, 0}, {101.6, 50.8}, {0, 50.8}}, 1e-12);
}

}  // namespace
}  // namespace tolgrasp
