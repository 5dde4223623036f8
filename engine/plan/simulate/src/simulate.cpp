#include "graspmap/plan/simulate.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <utility>

#include "graspmap/core/cancel.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/sim/trial_runner.hpp"

namespace graspmap {

namespace simulate_internal {

// A candidate's pose and every metric's score of it, from the sweep.
SimulatedTrial trial_of(const PlanResult& plan, const TrialCandidate& c, double standoff) {
  const PreparedTarget& t = plan.prepared->target;
  const SweepResult& r = plan.sweep;
  const size_t v = size_t(std::lower_bound(r.voxels.begin(), r.voxels.end(), c.surface) - r.voxels.begin());
  const uint64_t index = uint64_t(v) * r.rolls + c.roll;
  SimulatedTrial trial;
  trial.candidate = c;
  trial.voxel = t.surface.voxels[c.surface];
  trial.frame = candidate_frame(voxel_centre(trial.voxel, t.leaf), t.surface.normals[c.surface], standoff, c.roll,
                                r.rolls);
  for (const std::vector<double>& scores : r.scores) trial.scores.push_back(scores[index]);
  return trial;
}

}  // namespace simulate_internal

SimulateResult run_simulate_request(SimulateRequest request, SimulateHooks hooks) {
  using namespace simulate_internal;
  if (!request.plan.depths.empty())
    throw std::runtime_error("simulate: a capture trial tests one pose under every metric, whose best depths differ; "
                             "request one standoff, no depths");
  request.protocol.mass = request.plan.mass;
  request.protocol.density = request.plan.density;
  request.plan.keep_voxels = true;
  const std::atomic<bool>* cancel = hooks.plan.cancel;
  const double standoff = request.plan.standoff;
  const int threads = request.plan.threads;
  SimulateResult out;
  out.protocol = request.protocol;
  out.plan = run_plan_request(request.plan, std::move(hooks.plan));
  const PreparedPlan& job = *out.plan.prepared;
  const sim::TrialRunner runner(*job.voxels, job.target.leaf, job.gripper, request.protocol);
  for (const TrialCandidate& c : choose_trial_candidates(out.plan, request))
    out.trials.push_back(trial_of(out.plan, c, standoff));
  std::vector<Frame> frames;
  for (const SimulatedTrial& t : out.trials) frames.push_back(t.frame);
  const std::pair<uint64_t, uint64_t> block =
      hooks.trial_block ? hooks.trial_block(frames.size()) : std::pair<uint64_t, uint64_t>{0, frames.size()};
  out.block_begin = size_t(std::min<uint64_t>(block.first, frames.size()));
  out.block_end = std::max(out.block_begin, size_t(std::min<uint64_t>(block.second, frames.size())));
  sim::TrialRunOptions options;
  options.threads = threads;
  options.cancel = cancel;
  options.progress = hooks.trial_progress;
  options.begin = out.block_begin;
  options.end = out.block_end;
  out.threads = threads > 0 ? threads : omp_get_max_threads();
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<sim::TrialResult> results = runner.run(frames, options);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  throw_if_cancelled(cancel);
  for (size_t i = 0; i < results.size(); ++i) out.trials[out.block_begin + i].result = results[i];
  return out;
}

}  // namespace graspmap
