#include "core/part.h"

#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace tolgrasp {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A U-channel opening upward: its centre of mass lies in the slot, outside the outline.
std::vector<Vec2> UChannel() {
  return {{0, 0}, {6, 0}, {6, 4}, {5, 4}, {5, 1}, {1, 1}, {1, 4}, {0, 4}};
}

TEST(PartTest, ComInSlotOfUChannelIsAccepted) {
  Result<Part> part = MakePart("u", UChannel(), Vec2(3, 2));
  ASSERT_TRUE(part.ok()) << part.status().message();
  EXPECT_EQ(part->name, "u");
  EXPECT_EQ(part->p_PC, Vec2(3, 2));
  EXPECT_EQ(part->outline.size(), 8u);
  EXPECT_THAT(part->input_index, ElementsAre(0, 1, 2, 3, 4, 5, 6, 7));
}

TEST(PartTest, AbsentComIsTheAreaCentroid) {
  Result<Part> part = MakePart("u", UChannel(), std::nullopt);
  ASSERT_TRUE(part.ok()) << part.status().message();
  // Base 6x1 at y=0.5, two arms 1x3 at y=2.5: centroid y = (6*0.5 + 6*2.5) / 12 = 1.5.
  EXPECT_NEAR(part->p_PC.x(), 3.0, 1e-12);
  EXPECT_NEAR(part->p_PC.y(), 1.5, 1e-12);
}

TEST(PartTest, ComOutsideHullIsRejectedByName) {
  Result<Part> part = MakePart("u", UChannel(), Vec2(3, 4.5));
  ASSERT_FALSE(part.ok());
  EXPECT_EQ(part.status().message(),
            "part.center_of_mass: (3, 4.5) lies outside the convex hull of part.vertices");
  // On the hull boundary (the slot's mouth) is accepted.
  EXPECT_TRUE(MakePart("u", UChannel(), Vec2(3, 4)).ok());
}

TEST(PartTest, NonFiniteCom) {
  Result<Part> part = MakePart("u", UChannel(), Vec2(INFINITY, 1));
  ASSERT_FALSE(part.ok());
  EXPECT_THAT(part.status().message(), HasSubstr("part.center_of_mass: not finite"));
}

TEST(PartTest, OutlineErrorsNamePartVertices) {
  std::vector<Vec2> v = UChannel();
  v[5] = v[2];
  Result<Part> part = MakePart("u", v, std::nullopt);
  ASSERT_FALSE(part.ok());
  EXPECT_EQ(part.status().message(), "part.vertices[5]: repeats vertex 2 at (6, 4)");
}

TEST(PartTest, ClosingDuplicateIsDropped) {
  // GeoJSON / shapely / DXF / SVG convention: the ring repeats its first point at the end.
  std::vector<Vec2> v = UChannel();
  v.push_back(v.front());
  Result<Part> part = MakePart("u", v, std::nullopt);
  ASSERT_TRUE(part.ok()) << part.status().message();
  EXPECT_TRUE(part->closing_duplicate_dropped);
  EXPECT_EQ(part->outline.size(), 8u);
  EXPECT_THAT(part->input_index, ElementsAre(0, 1, 2, 3, 4, 5, 6, 7));
  Result<Part> open = MakePart("u", UChannel(), std::nullopt);
  ASSERT_TRUE(open.ok());
  EXPECT_FALSE(open->closing_duplicate_dropped);
  EXPECT_EQ(open->outline.vertices(), part->outline.vertices());
  EXPECT_EQ(open->p_PC, part->p_PC);
}

TEST(PartTest, ClosingDuplicateWithinRelativeToleranceOnly) {
  // Bounding-box diagonal of the U-channel: sqrt(6^2 + 4^2) = 7.2111; 1e-9 of it is 7.2e-9.
  std::vector<Vec2> v = UChannel();
  v.push_back(v.front() + Vec2(5e-9, 0));
  Result<Part> near = MakePart("u", v, std::nullopt);
  ASSERT_TRUE(near.ok()) << near.status().message();
  EXPECT_TRUE(near->closing_duplicate_dropped);
  // 1e-8 away is a real (tiny) edge, not a closing duplicate: the outline then folds back
  // onto itself and is refused as before.
  v.back() = v.front() + Vec2(1e-8, 0);
  Result<Part> far = MakePart("u", v, std::nullopt);
  ASSERT_FALSE(far.ok());
  EXPECT_THAT(far.status().message(), HasSubstr("part.vertices"));
  // Scale invariance: the same outline 1000x larger with a gap 1000x larger closes too.
  std::vector<Vec2> big;
  for (const Vec2& p : UChannel()) big.push_back(1000.0 * p);
  big.push_back(big.front() + Vec2(5e-6, 0));
  EXPECT_TRUE(MakePart("u", big, std::nullopt).ok());
}

TEST(PartTest, OtherRepeatsAreStillRefused) {
  std::vector<Vec2> v = UChannel();
  v.push_back(v.front());
  v[5] = v[2];
  Result<Part> part = MakePart("u", v, std::nullopt);
  ASSERT_FALSE(part.ok());
  EXPECT_EQ(part.status().message(), "part.vertices[5]: repeats vertex 2 at (6, 4)");
  // The first vertex repeated in the middle (not at the end) is not a closing duplicate.
  std::vector<Vec2> w = UChannel();
  w.insert(w.begin() + 4, w.front());
  Result<Part> middle = MakePart("u", w, std::nullopt);
  ASSERT_FALSE(middle.ok());
  EXPECT_EQ(middle.status().message(), "part.vertices[4]: repeats vertex 0 at (0, 0)");
  // A closed "triangle" of 3 points is 2 distinct points: refused as a repeat, not dropped.
  Result<Part> two = MakePart("t", {{0, 0}, {1, 0}, {0, 0}}, std::nullopt);
  ASSERT_FALSE(two.ok());
  EXPECT_EQ(two.status().message(), "part.vertices[2]: repeats vertex 0 at (0, 0)");
  // A closed triangle of 4 points is a triangle.
  EXPECT_TRUE(MakePart("t", {{0, 0}, {1, 0}, {0, 1}, {0, 0}}, std::nullopt).ok());
}

TEST(PartTest, InputIndexFollowsReversalAndMerge) {
  // Clockwise with a collinear vertex (index 1).
  std::vector<Vec2> v = {{0, 0}, {0, 1}, {0, 2}, {2, 2}, {2, 0}};
  Result<Part> part = MakePart("p", v, std::nullopt);
  ASSERT_TRUE(part.ok()) << part.status().message();
  ASSERT_EQ(part->outline.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(part->outline.vertex(i), v[static_cast<std::size_t>(part->input_index[i])]);
  }
}

}  // namespace
}  // namespace tolgrasp
