// The crop of a trial: the voxels within the radius (brute force), and the
// greedy merge: disjoint boxes whose union is exactly the crop, one box for
// a solid block, the same boxes every time.
#include <gtest/gtest.h>

#include <set>
#include <tuple>

#include "graspmap/sim/crop.hpp"
#include "sim_test_shapes.hpp"

namespace graspmap::sim {
namespace {

using Key = std::tuple<int32_t, int32_t, int32_t>;

std::set<Key> crop_keys(const CroppedVoxels& c) {
  std::set<Key> keys;
  for (int32_t k = 0; k < c.size[2]; ++k)
    for (int32_t j = 0; j < c.size[1]; ++j)
      for (int32_t i = 0; i < c.size[0]; ++i)
        if (c.at(i, j, k)) keys.insert({c.min.i + i, c.min.j + j, c.min.k + k});
  return keys;
}

// A hollow shell with a bar through it: many merged boxes of all shapes.
VoxelSet shell_and_bar() {
  VoxelSet s;
  s.leaf = 0.01;
  for (int32_t k = -8; k < 8; ++k)
    for (int32_t j = -8; j < 8; ++j)
      for (int32_t i = -8; i < 8; ++i) {
        const int r2 = (2 * i + 1) * (2 * i + 1) + (2 * j + 1) * (2 * j + 1) + (2 * k + 1) * (2 * k + 1);
        if (r2 <= 4 * 64 && r2 > 4 * 30) test::add_block(s, i, j, k, i + 1, j + 1, k + 1);
      }
  test::add_block(s, -12, -1, -2, 14, 2, 1);
  return s;
}

TEST(Crop, HoldsExactlyTheVoxelsWithinTheRadius) {
  const VoxelSet s = shell_and_bar();
  const VoxelRuns runs(s);
  const Vec3 centre{0.013, -0.021, 0.034};
  const double radius = 0.065;
  const CroppedVoxels c = crop_voxels(runs, s.leaf, centre, radius);
  std::set<Key> expected;
  for (const VoxelRun& r : runs.runs())
    for (int32_t i = r.i0; i < r.i1; ++i) {
      const Vec3 d = voxel_centre(Index3{i, r.j, r.k}, s.leaf) - centre;
      if (dot(d, d) <= radius * radius) expected.insert({i, r.j, r.k});
    }
  EXPECT_EQ(crop_keys(c), expected);
  EXPECT_EQ(c.count, expected.size());
}

TEST(Crop, MergedBoxesAreDisjointAndCoverTheCrop) {
  const VoxelSet s = shell_and_bar();
  const CroppedVoxels c = crop_voxels(VoxelRuns(s), s.leaf, {0.0, 0.0, 0.02}, 0.07);
  const std::vector<VoxelBox> boxes = merge_into_boxes(c);
  std::set<Key> covered;
  size_t voxels = 0;
  for (const VoxelBox& b : boxes)
    for (uint32_t dk = 0; dk < b.size[2]; ++dk)
      for (uint32_t dj = 0; dj < b.size[1]; ++dj)
        for (uint32_t di = 0; di < b.size[0]; ++di) {
          covered.insert({b.min.i + int32_t(di), b.min.j + int32_t(dj), b.min.k + int32_t(dk)});
          ++voxels;
        }
  EXPECT_EQ(voxels, covered.size()) << "boxes overlap";
  EXPECT_EQ(covered, crop_keys(c));
  EXPECT_LT(boxes.size(), c.count / 2) << "the merge should join voxels";
  const std::vector<VoxelBox> again = merge_into_boxes(crop_voxels(VoxelRuns(s), s.leaf, {0.0, 0.0, 0.02}, 0.07));
  ASSERT_EQ(again.size(), boxes.size());
  for (size_t b = 0; b < boxes.size(); ++b) {
    EXPECT_EQ(again[b].min, boxes[b].min);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(again[b].size[a], boxes[b].size[a]);
  }
}

TEST(Crop, ASolidBlockWithinTheRadiusIsOneBox) {
  const VoxelSet block = test::block_target(0.01, 3, -2, 5, 9, 2, 8);
  const CroppedVoxels c = crop_voxels(VoxelRuns(block), 0.01, {0.06, 0.0, 0.065}, 0.5);
  const std::vector<VoxelBox> boxes = merge_into_boxes(c);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].min, (Index3{3, -2, 5}));
  EXPECT_EQ(boxes[0].size[0], 6u);
  EXPECT_EQ(boxes[0].size[1], 4u);
  EXPECT_EQ(boxes[0].size[2], 3u);
}

TEST(Crop, FarFromTheTargetIsEmpty) {
  const VoxelSet block = test::block_target(0.01, 0, 0, 0, 4, 4, 4);
  const CroppedVoxels c = crop_voxels(VoxelRuns(block), 0.01, {1.0, 1.0, 1.0}, 0.1);
  EXPECT_EQ(c.count, 0u);
  EXPECT_TRUE(merge_into_boxes(c).empty());
}

}  // namespace
}  // namespace graspmap::sim
