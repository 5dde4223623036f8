// What a reader produces: occupied voxels as boxes of whole voxels, before
// the dense grid exists. A pruned octree leaf is one cube, a run one row.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap {

struct VoxelBox {
  Index3 min;
  uint32_t size[3] = {1, 1, 1};
};

// A reader's label of one voxel: an index into VoxelSet::label_names.
struct VoxelLabelEntry {
  Index3 voxel;
  uint32_t label;
};

struct VoxelSet {
  double leaf = 0;
  std::vector<VoxelBox> boxes;
  std::map<std::string, std::string> info;  // provenance from the reader
  std::vector<std::string> label_names;     // distinct labels, in order of first use
  std::vector<VoxelLabelEntry> labels;      // voxels that carry one (e.g. OBJ materials)
  // The index of `name` in label_names, added when new.
  uint32_t label_id(const std::string& name);
  // Appends `other`'s boxes and labels (merging several views; info is the
  // caller's to merge).
  void merge_voxels(const VoxelSet& other);
};

struct IndexBounds {
  Index3 lo, hi;  // inclusive
  bool empty = true;
};

IndexBounds bounds_of(const VoxelSet& set);

}  // namespace graspmap
