// import/outline_import on drawings built in code (no files): outer boundary choice, holes,
// nested and crossing loops, orientation, layer selection and the vertex limit.
#include "import/outline_import.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/polygon.h"

namespace tolgrasp {
namespace {

void AddRectangle(Drawing* d, Vec2 lo, Vec2 hi, const std::string& layer, const std::string& name,
                  bool clockwise = false) {
  std::vector<Vec2> p = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  if (clockwise) std::reverse(p.begin(), p.end());
  for (std::size_t i = 0; i < 4; ++i) {
    d->segments.push_back({p[i], p[(i + 1) % 4], std::nullopt, layer,
                           name + " segment " + std::to_string(i + 1)});
  }
}

TEST(ImportOutline, LargestLoopIsTheOuterBoundaryWhateverTheOrderAndOrientation) {
  Drawing d;
  AddRectangle(&d, {2, 2}, {4, 4}, "0", "A");              // a hole, listed first
  AddRectangle(&d, {0, 0}, {10, 8}, "0", "B", true);       // the outline, clockwise
  AddRectangle(&d, {5, 5}, {9, 7}, "0", "C");              // a second hole
  Result<ImportedOutline> o = ImportOutline(d, {}, "d");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->outer.source, "B");
  EXPECT_DOUBLE_EQ(o->outer.area, 80);
  EXPECT_GT(SignedArea(o->outer.vertices), 0);  // counter-clockwise on output
  ASSERT_EQ(o->holes.size(), 2u);
  EXPECT_EQ(o->holes[0].source, "A");
  EXPECT_DOUBLE_EQ(o->holes[1].area, 8);
}

TEST(ImportOutline, LoopCrossingTheOuterBoundaryIsAnError) {
  Drawing d;
  AddRectangle(&d, {0, 0}, {10, 8}, "0", "B");
  AddRectangle(&d, {8, 2}, {12, 4}, "0", "X");
  Result<ImportedOutline> o = ImportOutline(d, {}, "d");
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().message(),
            "d: the loop of X (area 8) touches or crosses the outer boundary, the loop of B, got "
            "2 of its 4 points outside");
}

TEST(ImportOutline, LayerSelectsAndScaleConverts) {
  Drawing d;
  d.layers = {"0", "CUT", "FRAME"};
  AddRectangle(&d, {0, 0}, {100, 100}, "FRAME", "F");
  AddRectangle(&d, {10, 10}, {30, 20}, "CUT", "P");
  OutlineImportOptions options;
  options.layer = "CUT";
  options.scale = 10;  // cm -> mm
  Result<ImportedOutline> o = ImportOutline(d, options, "d");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->outer.source, "P");
  EXPECT_DOUBLE_EQ(o->outer.area, 200 * 100);
  EXPECT_DOUBLE_EQ(o->size, 10 * std::hypot(20, 10));
  // Without the layer the frame is the outline and the part a hole inside it.
  Result<ImportedOutline> all = ImportOutline(d, {}, "d");
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->outer.source, "F");
  EXPECT_EQ(all->holes.size(), 1u);
}

TEST(ImportOutline, VertexLimitNamesTheChordTolerance) {
  Drawing d;
  d.segments.push_back({Vec2(1, 0), Vec2(1, 0), Arc{Vec2(0, 0), 1, 0, 2 * std::numbers::pi}, "0",
                        "CIRCLE #1"});
  OutlineImportOptions options;
  options.max_vertices = 50;
  Result<ImportedOutline> o = ImportOutline(d, options, "d");
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().code(), Status::Code::kResourceExhausted);
  EXPECT_EQ(o.status().message().rfind("d: --chord-tolerance: the outer boundary needs 133 "
                                       "vertices, more than the part limit of 50",
                                       0),
            0u)
      << o.status().message();
  options.chord_tolerance = 0.01;  // 4 asin(sqrt(0.005)) = 16.2 deg -> 23 chords
  Result<ImportedOutline> coarse = ImportOutline(d, options, "d");
  ASSERT_TRUE(coarse.ok()) << coarse.status().message();
  EXPECT_EQ(coarse->outer.vertices.size(), 23u);
}

TEST(ImportOutline, EmptyDrawing) {
  Drawing d;
  d.skipped.push_back({"SPLINE", "0", "not supported"});
  Result<ImportedOutline> o = ImportOutline(d, {}, "d");
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().message(),
            "d: no outline: the drawing has no LINE, ARC, CIRCLE, LWPOLYLINE or POLYLINE in model "
            "space; skipped: 1 SPLINE (not supported), got 0 segments");
}

}  // namespace
}  // namespace tolgrasp
