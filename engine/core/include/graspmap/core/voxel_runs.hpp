// The occupied voxels of a VoxelSet as disjoint runs along x, sorted by
// (k, j, i): a reader's boxes may overlap (views merged into one set), and
// everything that integrates over the voxels must count each voxel once.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "graspmap/core/voxel_set.hpp"

namespace graspmap {

// Voxels i0 .. i1 - 1 of row (j, k).
struct VoxelRun {
  int32_t k = 0, j = 0, i0 = 0, i1 = 0;
};

class VoxelRuns {
 public:
  explicit VoxelRuns(const VoxelSet& set);

  const std::vector<VoxelRun>& runs() const { return runs_; }
  bool empty() const { return runs_.empty(); }
  uint64_t voxel_count() const { return voxels_; }
  // The occupied voxels' bounding box (inclusive; empty when there are none).
  const IndexBounds& bounds() const { return bounds_; }
  // The runs of row (j, k), as [first, last).
  std::pair<const VoxelRun*, const VoxelRun*> row(int32_t j, int32_t k) const;
  bool occupied(Index3 v) const;

 private:
  std::vector<VoxelRun> runs_;
  uint64_t voxels_ = 0;
  IndexBounds bounds_;
};

}  // namespace graspmap
