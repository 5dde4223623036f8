// `graspmap simulate` through the facade (../shared/spec/simulate.md): the
// target prepared and every candidate scored as a plan does, the trial
// candidates chosen (spec section 3), and a capture trial run for each.
// Nothing here prints; the outputs are trial_outputs.hpp's.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/plan/plan.hpp"
#include "graspmap/sim/capture_trial.hpp"
#include "graspmap/sim/trial_protocol.hpp"

namespace graspmap {

struct SimulateRequest {
  PlanRequest plan;                 // target, gripper, metrics, rolls, top, threads; mass and density
  std::string candidates = "best";  // best | sample:N | FILE (a grasps.json or a CSV of i,j,k,roll)
  uint64_t seed = 1;                // for sample:N
  sim::TrialProtocol protocol;      // its mass and density are the plan's
};

// One candidate of the trials: a surface voxel and a roll.
struct TrialCandidate {
  uint32_t surface = 0;  // index into the prepared target's surface
  uint32_t roll = 0;
};

struct SimulatedTrial {
  TrialCandidate candidate;
  Index3 voxel;
  Frame frame;
  std::vector<double> scores;  // every requested metric's score of this candidate, in metric order
  sim::TrialResult result;
};

struct SimulateResult {
  PlanResult plan;
  sim::TrialProtocol protocol;  // as run
  std::vector<SimulatedTrial> trials;
  // The trials this process ran, [block_begin, block_end) of `trials`: all
  // of them unless SimulateHooks::trial_block split them; the others keep a
  // default result for the caller to fill (graspmap/backends/mpi/ranks.hpp).
  size_t block_begin = 0, block_end = 0;
  double seconds = 0;           // the trials alone
  int threads = 0;
};

struct SimulateHooks {
  PlanHooks plan;
  std::function<void(size_t, size_t)> trial_progress;  // (trials done, total), from one thread
  // Which of the n chosen trials this process runs, [begin, end); unset: all.
  // Every process still prepares the whole plan and chooses the same list,
  // so each trial has the bits one process gives it.
  std::function<std::pair<uint64_t, uint64_t>(uint64_t n)> trial_block;
};

// A simulate request over a plan's: the trial parameters (NAME=VALUE, spec
// section 2) set on the protocol, whose mass and density stand where the
// plan's request gives none (no mass; the default density). Throws for a bad
// assignment.
SimulateRequest simulate_request_of(PlanRequest plan, const std::vector<std::string>& trial_params,
                                    std::string candidates, uint64_t seed);

// The candidates of spec section 3 from a finished plan, in trial order:
// `best` the top grasps of each metric in metric then rank order, repeats
// dropped; `sample:N` stratified by the first metric's map score, each voxel
// at its best roll; a file's in its order. Throws std::runtime_error (one
// line) for a malformed spelling or file, and for a voxel that is not a
// surface voxel or a roll out of range.
std::vector<TrialCandidate> choose_trial_candidates(const PlanResult& plan, const SimulateRequest& request);

// prepare, sweep, choose, run the trials. Throws Interrupted when cancelled.
SimulateResult run_simulate_request(SimulateRequest request, SimulateHooks hooks = {});

}  // namespace graspmap
