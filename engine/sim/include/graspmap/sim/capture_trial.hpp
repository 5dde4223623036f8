// One capture trial (spec section 2): place, close, settle, then twelve
// disturbance tests from the settled state, on a thread's own workspace.
#pragma once

#include <array>
#include <string>

#include "graspmap/core/geometry.hpp"
#include "graspmap/sim/trial_geometry.hpp"
#include "graspmap/sim/trial_model.hpp"
#include "graspmap/sim/trial_protocol.hpp"

namespace graspmap::sim {

enum class TrialFailure { none, collision, no_contact, slipped };
// "collision", "no contact", "slipped"; "" for none (the outputs write null).
const char* failure_name(TrialFailure f);

constexpr int kDisturbanceTests = 12;

// A force (tests 0-5) or a torque (6-11) along +x, -x, +y, -y, +z, -z of the gripper frame.
struct DisturbanceTest {
  int axis = 0;         // 0..5: +x, -x, +y, -y, +z, -z
  bool torque = false;
  double reached = 0;   // N or N m: the load when the target slipped, or the limit
  double limit = 0;
};
// "+x", "-x", "+y", "-y", "+z", "-z".
const char* axis_name(int axis);

struct TrialResult {
  bool success = false;
  TrialFailure failure = TrialFailure::none;
  double held = 0;  // mean of reached / limit; 0 when the trial ended before the tests
  std::array<DisturbanceTest, kDisturbanceTests> tests;
};

// What stays fixed over a target's trials.
struct TrialConstants {
  double leaf = 0;
  Vec3 centre_of_mass;     // of the target, in its coordinates
  TrialProtocol protocol;
};

// Runs one candidate on `workspace`, whose model was compiled by
// trial_scene_xml with at least geometry.boxes.size() target boxes. A test
// fails when the target's centre of mass has moved more than slip_m, or its
// orientation turned more than slip_deg, from the settled pose (both in the
// gripper frame, which is the world of the scene).
TrialResult run_capture_trial(TrialWorkspace& workspace, const TrialConstants& constants, const Frame& candidate,
                              const TrialGeometry& geometry);

}  // namespace graspmap::sim
