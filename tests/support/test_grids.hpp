// Analytic test targets: occupancy grids filled by testing voxel centres.
#pragma once

#include <functional>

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

}  // namespace graspmap::test
