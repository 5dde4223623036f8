#include "disturbance.hpp"

#include <algorithm>
#include <cmath>

namespace graspmap::sim::detail {

namespace disturbance_internal {

double turned_degrees(const mjtNum* reference, const mjtNum* q) {
  mjtNum inverse[4], delta[4];
  mju_negQuat(inverse, reference);
  mju_mulQuat(delta, inverse, q);
  const double v = mju_norm3(delta + 1);
  return 2 * std::atan2(v, std::fabs(delta[0])) * 180 / M_PI;
}

// `reference` and `now`: a free joint's position (the centre of mass) and quaternion.
bool slipped(const mjtNum* reference, const mjtNum* now, const TrialProtocol& p) {
  mjtNum moved[3];
  mju_sub3(moved, now, reference);
  return mju_norm3(moved) > p.slip_m || turned_degrees(reference + 3, now + 3) > p.slip_deg;
}

}  // namespace disturbance_internal

void SavedState::save(const mjModel* m, const mjData* d) {
  qpos.assign(d->qpos, d->qpos + m->nq);
  qvel.assign(d->qvel, d->qvel + m->nv);
  warmstart.assign(d->qacc_warmstart, d->qacc_warmstart + m->nv);
  time = d->time;
}

void SavedState::restore(const mjModel* m, mjData* d) const {
  mju_copy(d->qpos, qpos.data(), m->nq);
  mju_copy(d->qvel, qvel.data(), m->nv);
  mju_copy(d->qacc_warmstart, warmstart.data(), m->nv);
  mju_zero(d->xfrc_applied, 6 * m->nbody);
  d->time = time;
}

// The load ramps linearly over ramp_s, then holds, applied at the centre of
// mass along the gripper's axes (the scene's world axes).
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
    if (disturbance_internal::slipped(reference, d->qpos + s.qpos, p)) {
      test.reached = value;
      return;
    }
  }
}

}  // namespace graspmap::sim::detail
