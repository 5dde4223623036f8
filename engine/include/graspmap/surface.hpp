// Surface voxels (spec section 2): occupied voxels with at least one of their
// 26 neighbours not occupied, in the spec's voxel order.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/core/geometry.hpp"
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

// The surface voxels among the occupied bits `x` of word w of a row, given
// the nine rows around it (dj-1..dj+1 x dk-1..dk+1, k-major; a null row is
// outside the grid): a voxel is interior when bit i is set in each of them
// shifted by -1, 0 and +1 (carrying across words). Shared by the CPU
// extraction and the CUDA kernel.
template <class Row>
GM_HD inline uint64_t surface_bits(const Row nb[9], int64_t w, int64_t wpr, uint64_t x) {
  uint64_t interior = ~uint64_t(0);
  for (int q = 0; q < 9; ++q) {
    const Row& n = nb[q];
    if (!n) return x;
    const uint64_t c = row_word(n, w);
    // Neighbour i-1 shifted up, i+1 shifted down, carrying across words.
    const uint64_t left = (c << 1) | (w > 0 ? row_word(n, w - 1) >> 63 : 0u);
    const uint64_t right = (c >> 1) | (w + 1 < wpr ? row_word(n, w + 1) << 63 : 0u);
    interior &= c & left & right;
  }
  return x & ~interior;
}

// Word-parallel: a voxel is interior when all 26 neighbours are occupied,
// computed with shifts and ANDs of the nine neighbouring rows' words, for
// the occupied words only. For either layout
// (instantiated for OccupancyGrid and SparseGrid), and through Grid.
template <class G>
Surface extract_surface(const G& g);
Surface extract_surface(const Grid& g);

}  // namespace graspmap
