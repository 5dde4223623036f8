#include "graspmap/sim/capture_trial.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "graspmap/sim/trial_scene.hpp"

namespace graspmap::sim {

namespace capture_trial_internal {

// Where the trial reads and writes in a compiled scene.
struct SceneIds {
  int target = 0, first_geom = 0, geoms = 0, qpos = 0, qvel = 0, negative_jaw = 0, positive_jaw = 0;
};

SceneIds scene_ids(const mjModel* m) {
  SceneIds s;
  s.target = mj_name2id(m, mjOBJ_BODY, kTargetBody);
  s.negative_jaw = mj_name2id(m, mjOBJ_BODY, kNegativeJawBody);
  s.positive_jaw = mj_name2id(m, mjOBJ_BODY, kPositiveJawBody);
  if (s.target < 0 || s.negative_jaw < 0 || s.positive_jaw < 0)
    throw std::logic_error("the trial model is not a trial scene");
  s.first_geom = m->body_geomadr[s.target];
  s.geoms = m->body_geomnum[s.target];
  s.qpos = m->jnt_qposadr[m->body_jntadr[s.target]];
  s.qvel = m->jnt_dofadr[m->body_jntadr[s.target]];
  return s;
}

// The crop's boxes in the target's body frame (origin at its centre of
// mass); the reserved geoms past them collide with nothing.
void write_crop(mjModel* m, const SceneIds& s, const TrialGeometry& g, double leaf, Vec3 com) {
  if (int(g.boxes.size()) > s.geoms) throw std::logic_error("the trial model reserves too few target boxes");
  for (int n = 0; n < s.geoms; ++n) {
    const int id = s.first_geom + n;
    const bool used = n < int(g.boxes.size());
    const VoxelBox& b = g.boxes[used ? n : 0];
    const double min[3] = {double(b.min.i), double(b.min.j), double(b.min.k)}, c[3] = {com.x, com.y, com.z};
    for (int a = 0; a < 3; ++a) {
      m->geom_pos[3 * id + a] = (min[a] + 0.5 * b.size[a]) * leaf - c[a];
      m->geom_size[3 * id + a] = 0.5 * b.size[a] * leaf;
    }
    m->geom_rbound[id] = mju_norm3(m->geom_size + 3 * id);
    m->geom_sameframe[id] = 0;  // the compiler's shortcut for a geom at its body's origin
    m->geom_contype[id] = 0;
    m->geom_conaffinity[id] = used ? 1 : 0;
  }
}

// The target at the candidate's pose in the gripper frame, at rest, the jaws open and driven.
void place(const mjModel* m, mjData* d, const SceneIds& s, const Frame& f, Vec3 com, double grip_force) {
  mj_resetData(m, d);
  const Vec3 r = com - f.o;
  const mjtNum pos[3] = {dot(f.x, r), dot(f.y, r), dot(f.z, r)};
  const mjtNum rot[9] = {f.x.x, f.x.y, f.x.z, f.y.x, f.y.y, f.y.z, f.z.x, f.z.y, f.z.z};
  mju_copy3(d->qpos + s.qpos, pos);
  mju_mat2Quat(d->qpos + s.qpos + 3, rot);
  for (int a = 0; a < m->nu; ++a) d->ctrl[a] = grip_force;
}

bool jaw_touches(const mjModel* m, const mjData* d, const SceneIds& s, int jaw) {
  for (int c = 0; c < d->ncon; ++c) {
    const int b1 = m->geom_bodyid[d->contact[c].geom1], b2 = m->geom_bodyid[d->contact[c].geom2];
    if ((b1 == s.target && b2 == jaw) || (b2 == s.target && b1 == jaw)) return true;
  }
  return false;
}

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

// The settled state the twelve tests start from.
struct SavedState {
  std::vector<mjtNum> qpos, qvel, warmstart;
  mjtNum time = 0;
  void save(const mjModel* m, const mjData* d) {
    qpos.assign(d->qpos, d->qpos + m->nq);
    qvel.assign(d->qvel, d->qvel + m->nv);
    warmstart.assign(d->qacc_warmstart, d->qacc_warmstart + m->nv);
    time = d->time;
  }
  void restore(const mjModel* m, mjData* d) const {
    mju_copy(d->qpos, qpos.data(), m->nq);
    mju_copy(d->qvel, qvel.data(), m->nv);
    mju_copy(d->qacc_warmstart, warmstart.data(), m->nv);
    mju_zero(d->xfrc_applied, 6 * m->nbody);
    d->time = time;
  }
};

double turned_degrees(const mjtNum* reference, const mjtNum* q) {
  mjtNum inverse[4], delta[4];
  mju_negQuat(inverse, reference);
  mju_mulQuat(delta, inverse, q);
  const double v = mju_norm3(delta + 1);
  return 2 * std::atan2(v, std::fabs(delta[0])) * 180 / M_PI;
}

bool slipped(const mjtNum* reference, const mjtNum* now, const TrialProtocol& p) {
  mjtNum moved[3];
  mju_sub3(moved, now, reference);
  return mju_norm3(moved) > p.slip_m || turned_degrees(reference + 3, now + 3) > p.slip_deg;
}

// One test: the load ramps linearly over ramp_s, then holds; it stops at the first slip.
void disturb(const mjModel* m, mjData* d, const SceneIds& s, const SavedState& settled, const TrialProtocol& p,
             DisturbanceTest& test) {
  settled.restore(m, d);
  const mjtNum* reference = settled.qpos.data() + s.qpos;
  const long steps = std::lround((p.ramp_s + p.hold_s) / m->opt.timestep);
  mjtNum* load = d->xfrc_applied + 6 * s.target + (test.torque ? 3 : 0) + test.axis / 2;
  const double sign = test.axis % 2 == 0 ? 1 : -1;
  test.reached = test.limit;
  for (long n = 1; n <= steps; ++n) {
    const double value = test.limit * std::min(n * m->opt.timestep / p.ramp_s, 1.0);
    *load = sign * value;
    mj_step(m, d);
    if (slipped(reference, d->qpos + s.qpos, p)) {
      test.reached = value;
      return;
    }
  }
}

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
  const TrialProtocol& p = constants.protocol;
  if (geometry.collides) return empty_result(TrialFailure::collision, p);
  mjModel* m = workspace.model();
  mjData* d = workspace.data();
  const SceneIds s = scene_ids(m);
  write_crop(m, s, geometry, constants.leaf, constants.centre_of_mass);
  place(m, d, s, candidate, constants.centre_of_mass, p.grip_force);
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
