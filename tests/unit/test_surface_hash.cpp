// The surface hash (surface_hash.hpp) against a brute-force lookup: every
// cell of the grid and a layer outside it, on an irregular solid near and
// far from the origin, gives the index of its voxel in the surface's own
// list (found by a linear scan of the voxels), or -1.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "graspmap/surface.hpp"
#include "graspmap/surface_hash.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

void expect_brute_force_indices(int32_t shift) {
  const double h = 0.01;
  const double sh = shift * h;
  // Lopsided: a bumpy ellipsoid with a thin fin, one voxel thick in x.
  VoxelSet set = test::voxels_where(h, {shift - 9, shift - 7, shift - 5}, {shift + 11, shift + 7, shift + 5},
                                    [&](const Vec3& q) {
                                      const Vec3 p{q.x - sh, q.y - sh, q.z - sh};
                                      const double r = 6 * h * (1 + 0.25 * std::sin(3 * p.x / h + p.y / h));
                                      return p.x * p.x + 2 * p.y * p.y + 3 * p.z * p.z < r * r ||
                                             (std::fabs(p.x - 9 * h) < 0.5 * h && std::fabs(p.y) < 5 * h);
                                    });
  const OccupancyGrid g = build_grid(set, 2);
  const Surface s = extract_surface(g);
  ASSERT_GT(s.voxels.size(), 100u);
  std::map<std::tuple<int32_t, int32_t, int32_t>, int64_t> brute;
  for (size_t v = 0; v < s.voxels.size(); ++v) brute[{s.voxels[v].i, s.voxels[v].j, s.voxels[v].k}] = int64_t(v);
  const SurfaceHash hash(s);
  ASSERT_FALSE(hash.empty());
  // At most half full, at least twice the surface in slots.
  EXPECT_GE(hash.bytes(), 2 * s.voxels.size() * sizeof(uint32_t));
  EXPECT_LT(hash.bytes(), 4 * s.voxels.size() * sizeof(uint32_t));
  const SurfaceView view = hash.view(s);
  const GridShape& sh3 = g.shape();
  uint64_t found = 0, interior = 0;
  for (int32_t k = sh3.min.k - 1; k <= sh3.min.k + int32_t(sh3.nz); ++k)
    for (int32_t j = sh3.min.j - 1; j <= sh3.min.j + int32_t(sh3.ny); ++j)
      for (int32_t i = sh3.min.i - 1; i <= sh3.min.i + int32_t(sh3.nx); ++i) {
        const auto it = brute.find({i, j, k});
        const int64_t want = it == brute.end() ? -1 : it->second;
        ASSERT_EQ(view.find(sh3, i, j, k), want) << i << " " << j << " " << k;
        found += want >= 0;
        interior += want < 0 && g.occupied(i, j, k);
      }
  EXPECT_EQ(found, s.voxels.size());
  EXPECT_GT(interior, 0u);  // occupied cells that are not surface voxels: misses
}

}  // namespace

TEST(SurfaceHash, FindsEverySurfaceVoxelAndNothingElse) { expect_brute_force_indices(0); }

TEST(SurfaceHash, FarFromTheOrigin) {
  expect_brute_force_indices(-40000);
  expect_brute_force_indices(25000);
}

TEST(SurfaceHash, EmptySurfaceFindsNothing) {
  const Surface s;
  const SurfaceHash hash(s);
  EXPECT_TRUE(hash.empty());
  EXPECT_EQ(hash.bytes(), 0u);
  const SurfaceView view = hash.view(s);
  EXPECT_EQ(view.slots, nullptr);
  GridShape shape;
  shape.nx = shape.ny = shape.nz = 4;
  EXPECT_EQ(view.find(shape, 1, 1, 1), -1);
}
