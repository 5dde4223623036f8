// What a reader produces: occupied voxels as boxes of whole voxels, before
// the dense grid exists. A pruned octree leaf is one cube, a run one row.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "graspmap/geometry.hpp"
#include "graspmap/grid.hpp"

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

// The grid shape over `b` grown by `margin` voxels on every side.
GridShape shape_with_margin(const IndexBounds& b, int32_t margin);

// Sets every voxel of the set's boxes in a grid of either layout.
template <class G>
void fill_boxes(G& g, const VoxelSet& set) {
  for (const VoxelBox& v : set.boxes)
    for (uint32_t dk = 0; dk < v.size[2]; ++dk)
      for (uint32_t dj = 0; dj < v.size[1]; ++dj)
        g.set_span(v.min.i, int32_t(int64_t(v.min.i) + v.size[0] - 1), int32_t(int64_t(v.min.j) + dj),
                   int32_t(int64_t(v.min.k) + dk));
}

// Refuses a grid of more than 10^18 dense bytes (before any product of its
// sizes is used) and a set with no voxel; returns its shape with `margin`.
GridShape checked_shape(const VoxelSet& set, int32_t margin);

// Allocates (after require_memory) and fills the dense grid.
OccupancyGrid build_grid(const VoxelSet& set, int32_t margin);

}  // namespace graspmap
