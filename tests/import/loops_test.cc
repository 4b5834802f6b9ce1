// import/loops and import/containment: loop assembly from shuffled and reversed segments,
// joins within the tolerance, degenerate segments, and the open / branching errors.
#include "import/loops.h"

#include <gtest/gtest.h>

#include <numbers>

#include "core/polygon.h"
#include "import/containment.h"

namespace tolgrasp {
namespace {

DrawingSegment Line(Vec2 a, Vec2 b, std::string source) {
  return {a, b, std::nullopt, "0", std::move(source)};
}

TEST(AssembleLoops, ShuffledReversedLinesMakeOneLoop) {
  // Unit square, edges out of order, two of them reversed, one end off by 1e-9.
  std::vector<DrawingSegment> s = {
      Line({1, 1}, {0, 1}, "LINE #1"), Line({1, 0}, {0, 0}, "LINE #2"),
      Line({0, 1}, {0, 0}, "LINE #3"), Line({1, 1e-9}, {1, 1}, "LINE #4")};
  Result<std::vector<Loop>> loops = AssembleLoops(s, 1e-6);
  ASSERT_TRUE(loops.ok()) << loops.status().message();
  ASSERT_EQ(loops->size(), 1u);
  const Loop& loop = loops->front();
  ASSERT_EQ(loop.size(), 4u);
  EXPECT_EQ(loop[0].segment, 0u);
  EXPECT_FALSE(loop[0].reversed);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(loop[i].to, loop[(i + 1) % 4].from);
  // Joined ends take the position of the node's first end in input order: (1, 0) of LINE #2.
  bool found = false;
  for (const LoopEdge& e : loop) found = found || e.from == Vec2(1, 0);
  EXPECT_TRUE(found);
}

TEST(AssembleLoops, CircleIsALoopOfItsOwnAndZeroLengthSegmentsAreDropped) {
  std::vector<DrawingSegment> s = {
      {Vec2(2, 0), Vec2(2, 0), Arc{Vec2(0, 0), 2, 0, 2 * std::numbers::pi}, "0", "CIRCLE #1"},
      Line({5, 5}, {6, 5}, "LINE #2"), Line({6, 5}, {6, 5}, "LINE #3 (zero length)"),
      Line({6, 5}, {5, 6}, "LINE #4"), Line({5, 6}, {5, 5}, "LINE #5")};
  Result<std::vector<Loop>> loops = AssembleLoops(s, 1e-9);
  ASSERT_TRUE(loops.ok()) << loops.status().message();
  ASSERT_EQ(loops->size(), 2u);
  EXPECT_EQ(loops->at(0).size(), 1u);
  EXPECT_EQ(loops->at(1).size(), 3u);
}

TEST(AssembleLoops, OpenChainNamesTheEndAndTheGap) {
  std::vector<DrawingSegment> s = {Line({0, 0}, {3, 0}, "LINE #1"),
                                   Line({3, 0}, {3, 3}, "LINE #2"),
                                   Line({3, 3}, {0, 0.5}, "LINE #3")};
  Result<std::vector<Loop>> loops = AssembleLoops(s, 1e-6);
  ASSERT_FALSE(loops.ok());
  EXPECT_EQ(loops.status().message(),
            "open outline: LINE #1 ends at (0, 0) with no other segment end within 1e-06 (the "
            "nearest free end is (0, 0.5), 0.5 away; --join-tolerance joins ends that close), "
            "got 2 free ends");
  // The same gap within a larger join tolerance closes.
  EXPECT_TRUE(AssembleLoops(s, 0.6).ok());
}

TEST(AssembleLoops, BranchNamesTheSegments) {
  std::vector<DrawingSegment> s = {
      Line({0, 0}, {1, 0}, "LINE #1"), Line({1, 0}, {0, 1}, "LINE #2"),
      Line({0, 1}, {0, 0}, "LINE #3"), Line({0, 0}, {-1, -1}, "LINE #4"),
      Line({-1, -1}, {-1, 0}, "LINE #5"), Line({-1, 0}, {0, 0}, "LINE #6")};
  Result<std::vector<Loop>> loops = AssembleLoops(s, 1e-6);
  ASSERT_FALSE(loops.ok());
  EXPECT_EQ(loops.status().message(),
            "outline branches: 4 segment ends meet at (0, 0) (a part outline is a set of closed "
            "loops), got LINE #1, LINE #3, LINE #4, LINE #6");
}

TEST(Containment, InsideOutsideBoundaryEitherOrientation) {
  std::vector<Vec2> square = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  for (int pass = 0; pass < 2; ++pass) {
    EXPECT_EQ(Locate(square, Vec2(1, 1)), Containment::kInside);
    EXPECT_EQ(Locate(square, Vec2(2, 4)), Containment::kBoundary);
    EXPECT_EQ(Locate(square, Vec2(4, 4)), Containment::kBoundary);
    EXPECT_EQ(Locate(square, Vec2(5, 2)), Containment::kOutside);
    EXPECT_EQ(Locate(square, Vec2(-1, 4)), Containment::kOutside);  // on an edge's line
    EXPECT_EQ(Locate(square, Vec2(2, 0.5)), Containment::kInside);
    std::reverse(square.begin(), square.end());
  }
  // A U shape: the slot is outside.
  const std::vector<Vec2> u = {{0, 0}, {6, 0}, {6, 4}, {5, 4}, {5, 1}, {1, 1}, {1, 4}, {0, 4}};
  EXPECT_EQ(Locate(u, Vec2(3, 2)), Containment::kOutside);
  EXPECT_EQ(Locate(u, Vec2(0.5, 3)), Containment::kInside);
  EXPECT_EQ(Locate(u, Vec2(3, 1)), Containment::kBoundary);
}

}  // namespace
}  // namespace tolgrasp
