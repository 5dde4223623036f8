// Analytic test targets: occupancy grids filled by testing voxel centres.
#pragma once

#include <functional>
#include <random>

#include "graspmap/grid.hpp"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::test {

// A voxel set of every voxel in [lo, hi] (inclusive indices) whose centre
// satisfies `inside`, as row runs.
inline VoxelSet voxels_where(double h, Index3 lo, Index3 hi,
                             const std::function<bool(const Vec3&)>& inside) {
  VoxelSet s;
  s.leaf = h;
  for (int32_t k = lo.k; k <= hi.k; ++k)
    for (int32_t j = lo.j; j <= hi.j; ++j)
      for (int32_t i = lo.i; i <= hi.i; ++i)
        if (inside(voxel_centre(Index3{i, j, k}, h))) {
          int32_t e = i;
          while (e + 1 <= hi.i && inside(voxel_centre(Index3{e + 1, j, k}, h))) ++e;
          VoxelBox b;
          b.min = {i, j, k};
          b.size[0] = uint32_t(e - i + 1);
          s.boxes.push_back(b);
          i = e;
        }
  return s;
}

// A solid box of whole voxels [lo, hi] (inclusive indices).
inline VoxelSet voxel_block(double h, Index3 lo, Index3 hi) {
  VoxelSet s;
  s.leaf = h;
  VoxelBox b;
  b.min = lo;
  b.size[0] = uint32_t(hi.i - lo.i + 1);
  b.size[1] = uint32_t(hi.j - lo.j + 1);
  b.size[2] = uint32_t(hi.k - lo.k + 1);
  s.boxes.push_back(b);
  return s;
}

// Appends the box of x * y * z voxels from `lo` to `s`.
inline void add_voxel_box(VoxelSet& s, Index3 lo, uint32_t x, uint32_t y, uint32_t z) {
  VoxelBox v;
  v.min = lo;
  v.size[0] = x, v.size[1] = y, v.size[2] = z;
  s.boxes.push_back(v);
}

// `count` random boxes of whole voxels (leaf 1 cm) around negative and
// positive indices, sized so that many cross the 64 x 8 x 8 brick
// boundaries and every third is longer than a row word.
inline VoxelSet random_boxes(uint32_t seed, int count) {
  std::mt19937 rng(seed);
  VoxelSet s;
  s.leaf = 0.01;
  for (int b = 0; b < count; ++b) {
    VoxelBox v;
    v.min = {int32_t(rng() % 300) - 170, int32_t(rng() % 40) - 23, int32_t(rng() % 30) - 17};
    v.size[0] = 1 + rng() % (b % 3 == 0 ? 150 : 9);
    v.size[1] = 1 + rng() % 11;
    v.size[2] = 1 + rng() % 7;
    s.boxes.push_back(v);
  }
  return s;
}

}  // namespace graspmap::test
