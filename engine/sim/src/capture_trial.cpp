#include "graspmap/sim/capture_trial.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "disturbance.hpp"
#include "scene_access.hpp"

namespace graspmap::sim {

namespace capture_trial_internal {

void run_steps(const mjModel* m, mjData* d, double seconds) {
  const long steps = std::lround(seconds / m->opt.timestep);
  for (long n = 0; n < steps; ++n) mj_step(m, d);
}

// MuJoCo reports overflows and instabilities in counters, not errors.
void require_clean_run(const mjData* d) {
  const int checked[] = {mjWARN_CONTACTFULL, mjWARN_CNSTRFULL, mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC};
  for (int w : checked)
    if (d->warning[w].number > 0)
      throw std::runtime_error(std::string("MuJoCo: ") + mju_warningText(w, d->warning[w].lastinfo) +
                               " during a capture trial");
}

// The placement accepts a body box overlapping voxel cubes by less than h/2
// (spec section 2, step 1). MuJoCo resolves an overlap at a speed of about
// depth / time constant whatever the mass (a 250 kg satellite overlapping a
// jaw by 2.5 mm leaves the close spinning at 0.3 rad/s and fails every test
// at the same few percent of its limit). So the place step pushes the bodies
// apart at rest: undriven steps with the stiffest contacts MuJoCo allows
// (time constant 2 steps), every velocity zeroed after each, so the overlap
// shrinks by about a quarter a step and leaves no momentum behind.
constexpr int kReliefSteps = 40;

void relieve_overlaps(mjModel* m, mjData* d) {
  const mjOption saved = m->opt;
  m->opt.enableflags |= mjENBL_OVERRIDE;
  m->opt.o_margin = 0;
  m->opt.o_solref[0] = 2 * m->opt.timestep;
  m->opt.o_solref[1] = 1;
  const mjtNum solimp[mjNIMP] = {0.9, 0.95, 0.001, 0.5, 2};  // trial_scene.cpp's geom default
  mju_copy(m->opt.o_solimp, solimp, mjNIMP);
  std::vector<mjtNum> ctrl(d->ctrl, d->ctrl + m->nu);
  mju_zero(d->ctrl, m->nu);
  for (int n = 0; n < kReliefSteps; ++n) {
    mj_step(m, d);
    mju_zero(d->qvel, m->nv);
    mju_zero(d->qacc_warmstart, m->nv);
  }
  mju_copy(d->ctrl, ctrl.data(), m->nu);
  m->opt = saved;
}

// Twelve tests at zero load: what a trial that ends before them reports.
TrialResult empty_result(TrialFailure failure, const TrialProtocol& p) {
  TrialResult r;
  r.failure = failure;
  for (int t = 0; t < kDisturbanceTests; ++t) {
    r.tests[t].axis = t % 6;
    r.tests[t].torque = t >= 6;
    r.tests[t].limit = r.tests[t].torque ? p.torque_max : p.force_max;
  }
  return r;
}

}  // namespace capture_trial_internal

const char* failure_name(TrialFailure f) {
  switch (f) {
    case TrialFailure::collision: return "collision";
    case TrialFailure::no_contact: return "no contact";
    case TrialFailure::slipped: return "slipped";
    case TrialFailure::none: break;
  }
  return "";
}

const char* axis_name(int axis) {
  static const char* names[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  return names[axis];
}

TrialResult run_capture_trial(TrialWorkspace& workspace, const TrialConstants& constants, const Frame& candidate,
                              const TrialGeometry& geometry) {
  using namespace capture_trial_internal;
  using namespace detail;
  const TrialProtocol& p = constants.protocol;
  if (geometry.collides) return empty_result(TrialFailure::collision, p);
  mjModel* m = workspace.model();
  mjData* d = workspace.data();
  const SceneIds s = scene_ids(m);
  write_crop(m, s, geometry, constants.leaf, constants.centre_of_mass);
  place(m, d, s, candidate, constants.centre_of_mass, p.grip_force);
  relieve_overlaps(m, d);
  run_steps(m, d, p.close_s);
  mj_forward(m, d);
  require_clean_run(d);
  if (!jaw_touches(m, d, s, s.negative_jaw) || !jaw_touches(m, d, s, s.positive_jaw))
    return empty_result(TrialFailure::no_contact, p);
  run_steps(m, d, p.settle_s);
  SavedState settled;
  settled.save(m, d);

  TrialResult r = empty_result(TrialFailure::none, p);
  double held = 0;
  bool all = true;
  for (DisturbanceTest& t : r.tests) {
    disturb(m, d, s, settled, p, t);
    require_clean_run(d);
    held += t.reached / t.limit;
    all = all && t.reached == t.limit;
  }
  r.held = held / kDisturbanceTests;
  r.success = all;
  r.failure = all ? TrialFailure::none : TrialFailure::slipped;
  return r;
}

}  // namespace graspmap::sim
