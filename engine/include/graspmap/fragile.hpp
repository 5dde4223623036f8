// Fragile zones: voxels of the target that no grasp may touch (gold foil, a
// dish). They live in a second bit grid of the occupancy grid's layout and
// shape, and a candidate is fragile when its region or body holds one of
// them, counted with the boxes of its collision test: by probe_fast's row
// spans, or, for the reference backend, by testing every voxel centre of
// each box's bounding range.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/grid_layout.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// The grid of `occupancy`'s layout and shape holding only those of
// `voxels` that are occupied in it.
Grid fragile_grid(const Grid& occupancy, const std::vector<Index3>& voxels);

// How fragile_candidates counts.
enum class FragileCount { Spans, BruteForce };

// 1 for each candidate (voxels[v] at roll k of `rolls`, index v*rolls + k)
// whose region or body box, posed with `standoff`, holds a voxel of
// `fragile`; 0 otherwise.
std::vector<uint8_t> fragile_candidates(const Grid& fragile, const Surface& s, const Gripper& g,
                                        const std::vector<uint32_t>& voxels, uint32_t rolls, double standoff,
                                        int threads, FragileCount how);

}  // namespace graspmap
