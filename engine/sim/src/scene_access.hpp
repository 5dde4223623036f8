// Where a capture trial reads and writes in a compiled trial scene: the
// target's reserved geoms, its free joint, the jaws' contacts.
#pragma once

#include <mujoco/mujoco.h>

#include "graspmap/core/geometry.hpp"
#include "graspmap/sim/trial_geometry.hpp"

namespace graspmap::sim::detail {

struct SceneIds {
  int target = 0, first_geom = 0, geoms = 0, qpos = 0, qvel = 0, negative_jaw = 0, positive_jaw = 0;
};

SceneIds scene_ids(const mjModel* m);

// The crop's boxes in the target's body frame (origin at its centre of
// mass); the reserved geoms past them collide with nothing.
void write_crop(mjModel* m, const SceneIds& s, const TrialGeometry& g, double leaf, Vec3 com);

// The target at the candidate's pose in the gripper frame, at rest, the jaws open and driven.
void place(const mjModel* m, mjData* d, const SceneIds& s, const Frame& f, Vec3 com, double grip_force);

// Whether the last forward pass found a contact between the target and `jaw`.
bool jaw_touches(const mjModel* m, const mjData* d, const SceneIds& s, int jaw);

}  // namespace graspmap::sim::detail
