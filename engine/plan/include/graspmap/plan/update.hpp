// Incremental maps (`graspmap update`): a plan's state (io/run_state.hpp)
// and a changed target in, the plan's result on the new target out, with
// only the candidates whose influence (graspmap/influence.hpp) meets a
// changed voxel scored again; every other candidate's terms and scores are
// the state's. The result is the one a full plan of the request gives.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/io/run_state.hpp"
#include "graspmap/plan/plan.hpp"

namespace graspmap {

// The options that shape a plan's scores, as (name, exact text): leaf,
// gripper and its boxes, metrics and their parameters, rolls, standoff,
// normal radius, region of interest, approach clearance. What a state
// records and an update must match.
std::vector<std::pair<std::string, std::string>> score_options(const PreparedPlan& p, const PlanRequest& q);

// The state of a finished plan, whose request kept its voxels
// (PlanRequest::keep_voxels).
io::RunState run_state_of(const PlanResult& r, const PlanRequest& q);

// What a state cannot stand for, or a state that does not fit the request
// (which option differs: its name, the state's value, the request's).
struct UpdateRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Refuses (throws UpdateRefused) a request whose state could not be
// reproduced: one voxel (`at`). Called before anything is read.
void check_state_request(const PlanRequest& q);

struct UpdateResult {
  PlanResult plan;
  uint64_t changed_voxels = 0;  // occupied in exactly one of the two targets
  uint64_t rescored = 0;        // candidate voxels scored again (the rest reused)
  std::string rescored_why;     // why every candidate was scored again, or ""
  double seconds_dirty = 0;     // finding them
};

// Prepares the request's target (the normals no changed voxel reaches
// taken from `earlier`), finds the candidates a changed voxel can reach,
// scores them and takes every other one from `earlier`'s records, decoded
// straight into the result. Throws UpdateRefused when `earlier` does not
// match the request's score options, or for a request check_state_request
// refuses or the mpi backend; std::runtime_error for corrupt records.
UpdateResult run_update(PlanRequest request, io::OpenedRunState earlier, PlanHooks hooks = {});

}  // namespace graspmap
