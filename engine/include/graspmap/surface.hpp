// Surface voxels (spec section 2): occupied voxels with at least one of their
// 26 neighbours not occupied, in the spec's voxel order.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/geometry.hpp"
#include "graspmap/grid_layout.hpp"

namespace graspmap {

struct Surface {
  std::vector<Index3> voxels;   // ascending (k, j, i)
  std::vector<uint64_t> keys;   // grid.linear() of each voxel, ascending
  std::vector<Vec3> normals;    // unit inward normals, filled by estimate_normals

  // Index of the surface voxel at (i,j,k) of a grid of shape `g` (its keys
  // are g.linear()), or -1 when it is not one.
  int64_t find_in(const GridShape& g, int32_t i, int32_t j, int32_t k) const;
  template <class G>
  int64_t find(const G& g, int32_t i, int32_t j, int32_t k) const {
    return find_in(g.shape(), i, j, k);
  }
};

// Word-parallel: a voxel is interior when all 26 neighbours are occupied,
// computed with shifts and ANDs of the nine neighbouring rows' words, for
// the occupied words only. For either layout
// (instantiated for OccupancyGrid and SparseGrid), and through Grid.
template <class G>
Surface extract_surface(const G& g);
Surface extract_surface(const Grid& g);

}  // namespace graspmap
