// The reference path's occupancy oracle: one liboctomap search per lookup,
// keys = index + 32768 (spec section 1). The plain, slow path that the fast
// one is checked and benchmarked against (`--backend reference`).
#pragma once

#include <octomap/OcTree.h>

#include <memory>

#include "graspmap/grid.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// The grid's occupied voxels as a pruned OcTree, set by key.
inline std::unique_ptr<octomap::OcTree> octree_of(const OccupancyGrid& g) {
  auto t = std::make_unique<octomap::OcTree>(g.leaf());
  const GridShape& s = g.shape();
  for (int64_t dk = 0; dk < s.nz; ++dk)
    for (int64_t dj = 0; dj < s.ny; ++dj)
      for (int64_t di = 0; di < s.nx; ++di) {
        int32_t i = int32_t(s.min.i + di), j = int32_t(s.min.j + dj), k = int32_t(s.min.k + dk);
        if (g.occupied(i, j, k))
          t->updateNode(octomap::OcTreeKey(uint16_t(i + 32768), uint16_t(j + 32768), uint16_t(k + 32768)),
                        true, true);
      }
  t->updateInnerOccupancy();
  t->prune();  // as OctoMap itself stores a map
  return t;
}

struct OctreeOracle {
  const octomap::OcTree* tree;
  bool operator()(int32_t i, int32_t j, int32_t k) const {
    if (i < -32768 || i > 32767 || j < -32768 || j > 32767 || k < -32768 || k > 32767) return false;
    octomap::OcTreeNode* n =
        tree->search(octomap::OcTreeKey(uint16_t(i + 32768), uint16_t(j + 32768), uint16_t(k + 32768)));
    return n && tree->isNodeOccupied(n);
  }
};

}  // namespace graspmap
