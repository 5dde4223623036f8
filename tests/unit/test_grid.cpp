// The dense grid: layout, row-span popcounts, accessor, surface extraction.
#include <gtest/gtest.h>

#include <random>

#include "graspmap/grid.hpp"
#include "graspmap/surface.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

// A grid 200 voxels wide from x = -70 whose row (j, k) holds random voxels,
// each with probability 1 / one_in; `ref` says which (index x + 70).
OccupancyGrid random_row(GridShape s, int j, int k, unsigned one_in, std::mt19937& rng, std::vector<bool>& ref) {
  s.min.i = -70;
  s.nx = 200;
  OccupancyGrid g(0.01, s);
  ref.assign(200, false);
  for (int i = 0; i < 200; ++i)
    if (rng() % one_in == 0) {
      ref[size_t(i)] = true;
      g.set(-70 + i, j, k);
    }
  return g;
}

}  // namespace

TEST(Grid, RowSpanCountMatchesBruteForce) {
  GridShape s;
  s.min = {-70, 3, -2};
  s.ny = 3;
  s.nz = 2;
  std::mt19937 rng(7);
  std::vector<bool> ref;
  const OccupancyGrid g = random_row(s, 4, -1, 3, rng, ref);
  for (int trial = 0; trial < 2000; ++trial) {
    int a = int(rng() % 260) - 100, b = int(rng() % 260) - 100;  // also outside the grid
    if (a > b) std::swap(a, b);
    uint64_t n = 0;
    for (int i = a; i <= b; ++i)
      if (i >= -70 && i < 130 && ref[size_t(i + 70)]) ++n;
    ASSERT_EQ(g.count_span(a, b, 4, -1), n) << a << " " << b;
  }
  EXPECT_EQ(g.count_span(-1000, 1000, 3, -1), 0u);  // an empty row
  EXPECT_EQ(g.count_span(-1000, 1000, 99, -1), 0u); // a row outside the grid
}

// row_any over a span's masks computed once (row_span_mask): whether a
// voxel of the span is occupied, by brute force, for spans inside, across and
// outside a row of sparse voxels (so that many spans hold none).
TEST(Grid, RowAnyMatchesBruteForce) {
  GridShape s;
  s.min = {-70, 0, 0};
  s.nx = 200;
  s.ny = 1;
  s.nz = 1;
  std::mt19937 rng(11);
  std::vector<bool> ref;
  const OccupancyGrid g = random_row(s, 0, 0, 23, rng, ref);
  int some = 0, none = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    int a = int(rng() % 300) - 120, b = a + int(rng() % (trial % 2 ? 12 : 150));
    bool any = false;
    for (int i = a; i <= b; ++i) any = any || (i >= -70 && i < 130 && ref[size_t(i + 70)]);
    ASSERT_EQ(row_any(g.row(0, 0), row_span_mask(s.min.i, s.nx, a, b)), any) << a << " " << b;
    (any ? some : none) += 1;
  }
  EXPECT_GT(some, 300);
  EXPECT_GT(none, 300);
  EXPECT_FALSE(row_any(g.row(0, 0), row_span_mask(s.min.i, s.nx, 200, 100)));  // an empty span
}

TEST(Grid, SetSpanAndAccessor) {
  GridShape s;
  s.min = {0, 0, 0};
  s.nx = 130;
  s.ny = 2;
  s.nz = 2;
  OccupancyGrid g(0.01, s);
  g.set_span(60, 70, 1, 1);
  g.set_span(-5, 2, 0, 0);     // clipped at the grid's start
  g.set_span(128, 400, 0, 1);  // clipped at its end
  EXPECT_EQ(g.count_all(), 11u + 3u + 2u);
  GridAccessor acc(g);
  for (int i = -2; i < 140; ++i) {
    bool want = (i >= 60 && i <= 70);
    EXPECT_EQ(acc.occupied(i, 1, 1), want) << i;
    EXPECT_EQ(g.occupied(i, 1, 1), want) << i;
  }
  EXPECT_FALSE(acc.occupied(65, 5, 1));
  EXPECT_EQ(s.bytes(), 3u * 4u * 8u);
}

TEST(Grid, MemoryGuardRefusesWithEstimate) {
  try {
    require_memory(uint64_t(1) << 62, "a test grid");
    FAIL() << "a 4 EiB grid was accepted";
  } catch (const std::runtime_error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("a test grid needs"), std::string::npos) << m;
    EXPECT_NE(m.find("GiB"), std::string::npos) << m;
  }
  EXPECT_GT(available_memory_bytes(), 0u);
}

TEST(Grid, BuildGridRefusesAbsurdTargets) {
  VoxelSet s;
  s.leaf = 0.001;
  VoxelBox a, b;
  a.min = {-2000000000, 0, 0};
  b.min = {2000000000, 2000000000, 2000000000};
  s.boxes = {a, b};
  EXPECT_THROW(build_grid(s, 10), std::runtime_error);
}

TEST(Surface, SolidBlockHasOnlyItsShell) {
  OccupancyGrid g = build_grid(test::voxel_block(0.01, {0, 0, 0}, {9, 6, 4}), 3);
  Surface s = extract_surface(g);
  // 10 x 7 x 5 block: all minus the 8 x 5 x 3 interior.
  EXPECT_EQ(s.voxels.size(), size_t(10 * 7 * 5 - 8 * 5 * 3));
  EXPECT_EQ(g.count_all(), uint64_t(10 * 7 * 5));
  for (size_t v = 1; v < s.keys.size(); ++v) EXPECT_LT(s.keys[v - 1], s.keys[v]);  // voxel order
  EXPECT_GE(s.find(g, 0, 0, 0), 0);
  EXPECT_EQ(s.find(g, 4, 3, 2), -1);  // interior
  EXPECT_EQ(s.find(g, 50, 3, 2), -1); // outside
}

TEST(Surface, DiagonalNeighboursCount) {
  // A voxel whose only free neighbour is a corner one is still surface
  // (26-neighbourhood): a 3x3x3 block minus one corner leaves the centre exposed.
  VoxelSet set = test::voxel_block(0.01, {0, 0, 0}, {2, 2, 2});
  OccupancyGrid full = build_grid(set, 2);
  EXPECT_EQ(extract_surface(full).voxels.size(), 26u);
  GridShape sh = full.shape();
  OccupancyGrid g(0.01, sh);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        if (!(i == 0 && j == 0 && k == 0)) g.set(i, j, k);
  EXPECT_EQ(extract_surface(g).voxels.size(), 26u);
  EXPECT_GE(extract_surface(g).find(g, 1, 1, 1), 0);
}
