// The approach corridor: the gripper reaches its pose by moving along its
// approach axis (frame y), so every body box sweeps the volume from where
// it was a distance L back along -y to the pose. A box swept along one of
// its own axes is a box: the body box with its -y face moved back by L. A
// candidate's corridor count is the occupied voxels whose centre lies in
// one of those swept boxes, outside every body box at the pose (those are
// its collisions) and outside the graspable region, each counted once.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/grid_layout.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// The gripper whose body boxes are g's swept back along -y by `clearance` metres.
Gripper swept_back_gripper(const Gripper& g, double clearance);

// How corridor_counts counts: the row spans of probe_fast (the swept body's
// collisions less the posed body's), or every voxel centre of each swept
// box's bounding range tested with box_contains.
enum class CorridorCount { Spans, BruteForce };

// The corridor count of each candidate (voxels[v] at roll k of `rolls`,
// index v*rolls + k) of gripper g posed with `standoff` over `occupancy`.
std::vector<uint32_t> corridor_counts(const Grid& occupancy, const Surface& s, const Gripper& g, double clearance,
                                      const std::vector<uint32_t>& voxels, uint32_t rolls, double standoff,
                                      int threads, CorridorCount how);

}  // namespace graspmap
