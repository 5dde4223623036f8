// Surface voxels (spec section 2): occupied voxels with at least one of their
// 26 neighbours not occupied, in the spec's voxel order.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/geometry.hpp"
#include "graspmap/grid.hpp"

namespace graspmap {

struct Surface {
  std::vector<Index3> voxels;   // ascending (k, j, i)
  std::vector<uint64_t> keys;   // grid.linear() of each voxel, ascending
  std::vector<Vec3> normals;    // unit inward normals, filled by estimate_normals

  // Index of the surface voxel at (i,j,k), or -1 when it is not one.
  int64_t find(const OccupancyGrid& g, int32_t i, int32_t j, int32_t k) const;
};

// Word-parallel: a voxel is interior when all 26 neighbours are occupied,
// computed with shifts and ANDs over whole rows.
Surface extract_surface(const OccupancyGrid& g);

}  // namespace graspmap
