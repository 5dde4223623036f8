// Voxel targets and candidate frames for the capture-trial tests.
#pragma once

#include <cstdint>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::sim::test {

// Adds the voxels i0..i1-1 x j0..j1-1 x k0..k1-1 as one box.
inline void add_block(VoxelSet& set, int32_t i0, int32_t j0, int32_t k0, int32_t i1, int32_t j1, int32_t k1) {
  VoxelBox b;
  b.min = {i0, j0, k0};
  b.size[0] = uint32_t(i1 - i0);
  b.size[1] = uint32_t(j1 - j0);
  b.size[2] = uint32_t(k1 - k0);
  set.boxes.push_back(b);
}

inline VoxelSet block_target(double leaf, int32_t i0, int32_t j0, int32_t k0, int32_t i1, int32_t j1, int32_t k1) {
  VoxelSet set;
  set.leaf = leaf;
  add_block(set, i0, j0, k0, i1, j1, k1);
  return set;
}

// The gripper frame with the world's axes (x closing, y approach, z
// binormal) whose region, 0 <= y <= depth, is centred on `centre`.
inline Frame frame_centred_on(Vec3 centre, double depth) {
  return {{centre.x, centre.y - depth / 2, centre.z}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
}

}  // namespace graspmap::sim::test
