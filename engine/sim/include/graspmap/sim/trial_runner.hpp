// Capture trials of many candidates on one target: the target's voxels, mass
// properties and gripper are prepared once, one scene is compiled for the
// list, and the trials run in parallel with one workspace per thread.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/core/mass_properties.hpp"
#include "graspmap/core/voxel_runs.hpp"
#include "graspmap/core/voxel_set.hpp"
#include "graspmap/sim/capture_trial.hpp"
#include "graspmap/sim/gripper_parts.hpp"
#include "graspmap/sim/trial_protocol.hpp"

namespace graspmap::sim {

struct TrialRunOptions {
  int threads = 0;                          // <= 0: OpenMP's default
  const std::atomic<bool>* cancel = nullptr;  // polled before each trial: throws Interrupted
  // Called on the calling thread only, after each trial it ran, with the
  // number finished so far (for a progress bar).
  std::function<void(size_t done, size_t total)> progress;
  // Only the candidates [begin, end) run (end past the list: to its end). The
  // scene still reserves boxes for the whole list's largest crop, so every
  // block of one list gives the bits the whole list gives (--backend mpi).
  size_t begin = 0, end = SIZE_MAX;
};

class TrialRunner {
 public:
  // Throws std::runtime_error (one line) for a target without voxels, a
  // mass that is not positive, an invalid gripper or one without jaw boxes.
  TrialRunner(const VoxelSet& target, const Gripper& gripper, const TrialProtocol& protocol);
  // The same from the target's voxels already as runs (a prepared plan's).
  TrialRunner(VoxelRuns voxels, double leaf, const Gripper& gripper, const TrialProtocol& protocol);

  const MassProperties& mass_properties() const { return mass_; }
  // The crop's radius: crop x the gripper's reach.
  double crop_radius() const { return crop_radius_; }

  // One result per candidate of [options.begin, options.end), in candidate
  // order, the same bits for any thread count. Throws the error of the lowest failing candidate (an empty
  // crop, a MuJoCo failure) or Interrupted.
  std::vector<TrialResult> run(const std::vector<Frame>& candidates, const TrialRunOptions& options) const;
  std::vector<TrialResult> run(const std::vector<Frame>& candidates, int threads) const {
    TrialRunOptions o;
    o.threads = threads;
    return run(candidates, o);
  }

 private:
  double leaf_;
  Gripper gripper_;
  GripperParts parts_;
  TrialProtocol protocol_;
  VoxelRuns voxels_;
  MassProperties mass_;
  double crop_radius_;
};

}  // namespace graspmap::sim
