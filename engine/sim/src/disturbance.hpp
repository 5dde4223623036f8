// The disturbance tests of a capture trial (spec section 2, step 4): each
// starts from the saved settled state and stops at the target's first slip.
#pragma once

#include <mujoco/mujoco.h>

#include <vector>

#include "graspmap/sim/capture_trial.hpp"
#include "scene_access.hpp"

namespace graspmap::sim::detail {

// The settled state the twelve tests start from: with the warm start, a
// restored test steps exactly as the first one would.
struct SavedState {
  std::vector<mjtNum> qpos, qvel, warmstart;
  mjtNum time = 0;
  void save(const mjModel* m, const mjData* d);
  void restore(const mjModel* m, mjData* d) const;
};

// Runs `test` (its axis, kind and limit set) and fills in the load reached.
void disturb(const mjModel* m, mjData* d, const SceneIds& s, const SavedState& settled, const TrialProtocol& p,
             DisturbanceTest& test);

}  // namespace graspmap::sim::detail
