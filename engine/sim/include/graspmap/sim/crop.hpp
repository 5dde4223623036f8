// The target's collision geometry of one trial (spec section 1): the occupied
// voxels whose centres lie within a radius of the grasp origin, and those
// voxels merged into few axis-aligned boxes.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/voxel_runs.hpp"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::sim {

// Occupied voxels of a local block of the lattice, one byte each, x fastest.
struct CroppedVoxels {
  Index3 min;              // the block's first voxel
  int32_t size[3] = {};    // its extent in voxels
  std::vector<uint8_t> occupied;
  uint64_t count = 0;      // occupied voxels in the block

  bool at(int32_t di, int32_t dj, int32_t dk) const {
    return occupied[(size_t(dk) * size[1] + dj) * size[0] + di] != 0;
  }
};

// The occupied voxels whose centres lie within `radius` (inclusive) of
// `centre`, over the part of the target's bounds the sphere reaches. Throws
// std::runtime_error (one line) when that block exceeds 2^28 voxels.
CroppedVoxels crop_voxels(const VoxelRuns& voxels, double leaf, Vec3 centre, double radius);

// A deterministic greedy merge: from each first voxel not yet covered (in
// k, j, i order) a box grows along x, then y, then z while every voxel it
// adds is occupied and uncovered. The boxes are disjoint and cover the crop.
std::vector<VoxelBox> merge_into_boxes(const CroppedVoxels& crop);

}  // namespace graspmap::sim
