// What a trial needs of the target at one candidate: whether the open
// gripper already collides (spec section 2, step 1) and the crop's boxes.
#pragma once

#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/core/voxel_runs.hpp"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::sim {

struct TrialGeometry {
  bool collides = false;         // a body box overlaps a voxel by more than h/2
  std::vector<VoxelBox> boxes;   // the crop, merged (none when it collides: the trial ends there)
};

// The crop of `radius` around the candidate's origin. A body box overlaps a
// voxel by more than h/2 when the voxel's centre lies strictly inside it; a
// box at most h thick along an axis is first widened to just over h, away
// from the region, so that it cannot hide between voxel centres.
// Throws std::runtime_error (one line) when the crop holds no voxel.
TrialGeometry trial_geometry(const VoxelRuns& voxels, double leaf, const Frame& candidate,
                             const Gripper& gripper, double radius);

}  // namespace graspmap::sim
