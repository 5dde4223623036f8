#include "graspmap/sim/trial_runner.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <utility>

#include "graspmap/core/cancel.hpp"
#include "graspmap/core/parallel_error.hpp"
#include "graspmap/sim/trial_model.hpp"
#include "graspmap/sim/trial_scene.hpp"

namespace graspmap::sim {

namespace trial_runner_internal {

int thread_count(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

// At least one box, so that the scene is the same whatever the list holds
// when every candidate collides.
int reserved_boxes(const std::vector<TrialGeometry>& geometry) {
  size_t most = 1;
  for (const TrialGeometry& g : geometry) most = std::max(most, g.boxes.size());
  return int(most);
}

}  // namespace trial_runner_internal

TrialRunner::TrialRunner(const VoxelSet& target, const Gripper& gripper, const TrialProtocol& protocol)
    : TrialRunner(VoxelRuns(target), target.leaf, gripper, protocol) {}

TrialRunner::TrialRunner(VoxelRuns voxels, double leaf, const Gripper& gripper, const TrialProtocol& protocol)
    : leaf_(leaf),
      gripper_((validate_gripper(gripper), gripper)),
      parts_(split_gripper(gripper)),
      protocol_(protocol),
      voxels_(std::move(voxels)),
      mass_(graspmap::mass_properties(voxels_, leaf, protocol.mass, protocol.density)),
      crop_radius_(protocol.crop * gripper.reach()) {}

std::vector<TrialResult> TrialRunner::run(const std::vector<Frame>& candidates,
                                          const TrialRunOptions& options) const {
  using namespace trial_runner_internal;
  if (candidates.empty()) return {};
  const int n = int(candidates.size());
  const int nthreads = thread_count(options.threads);
  std::vector<TrialGeometry> geometry(candidates.size());
  ParallelError crop_error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (int c = 0; c < n; ++c)
    if (!crop_error.skips(c))
      crop_error.run(c, [&] {
        throw_if_cancelled(options.cancel);
        geometry[c] = trial_geometry(voxels_, leaf_, candidates[c], gripper_, crop_radius_);
      });
  crop_error.rethrow();

  const TrialModel compiled(trial_scene_xml(gripper_, parts_, mass_, protocol_, reserved_boxes(geometry), leaf_));
  const TrialConstants constants{leaf_, mass_.centre_of_mass, protocol_};
  const int begin = int(std::min(options.begin, candidates.size()));
  const int end = int(std::min(options.end, candidates.size()));
  std::vector<TrialResult> results(size_t(std::max(end - begin, 0)));
  std::atomic<size_t> done{0};
  ParallelError trial_error;
#pragma omp parallel num_threads(nthreads)
  {
    std::unique_ptr<TrialWorkspace> workspace;
    trial_error.run(0, [&] { workspace = std::make_unique<TrialWorkspace>(compiled); });
#pragma omp for schedule(dynamic, 1)
    for (int c = begin; c < end; ++c) {
      if (!workspace || trial_error.skips(c)) continue;
      trial_error.run(c, [&] {
        throw_if_cancelled(options.cancel);
        results[size_t(c - begin)] = run_capture_trial(*workspace, constants, candidates[c], geometry[c]);
      });
      const size_t finished = done.fetch_add(1) + 1;
      if (options.progress && omp_get_thread_num() == 0)
        trial_error.run(c, [&] { options.progress(finished, results.size()); });
    }
  }
  trial_error.rethrow();
  return results;
}

}  // namespace graspmap::sim
