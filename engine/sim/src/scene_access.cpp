#include "scene_access.hpp"

#include <stdexcept>

#include "graspmap/sim/trial_scene.hpp"

namespace graspmap::sim::detail {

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

}  // namespace graspmap::sim::detail
