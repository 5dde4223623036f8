// A reader's voxel set made into a grid: its bounds grown by a margin,
// checked against the index range and the memory budget, then filled.
#pragma once

#include <cstdint>

#include "graspmap/core/voxel_set.hpp"
#include "graspmap/grid.hpp"

namespace graspmap {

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
