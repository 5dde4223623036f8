// The reference path's occupancy oracle: one liboctomap search per lookup,
// keys = index + 32768 (spec section 1). The plain, slow path that the fast
// one is checked and benchmarked against (`--backend reference`).
#pragma once

#include <octomap/OcTree.h>

#include <memory>

#include "graspmap/grid.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// The grid's occupied voxels (either layout) as a pruned OcTree, set by key.
template <class G>
std::unique_ptr<octomap::OcTree> octree_of(const G& g) {
  auto t = std::make_unique<octomap::OcTree>(g.leaf());
  const GridShape& s = g.shape();
  g.for_each_word([&](int64_t w, int64_t dj, int64_t dk, uint64_t v) {
    while (v) {
      const int b = __builtin_ctzll(v);
      v &= v - 1;
      const int32_t i = int32_t(s.min.i + w * 64 + b), j = int32_t(s.min.j + dj), k = int32_t(s.min.k + dk);
      t->updateNode(octomap::OcTreeKey(uint16_t(i + 32768), uint16_t(j + 32768), uint16_t(k + 32768)), true, true);
    }
  });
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
