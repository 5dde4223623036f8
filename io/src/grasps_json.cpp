#include "graspmap/io/grasps_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "graspmap/io/atomic_file.hpp"

namespace graspmap::io {

using ojson = nlohmann::ordered_json;

static ojson vec(const Vec3& v) { return ojson::array({v.x, v.y, v.z}); }

static ojson terms_json(const ProbeTerms& t, uint32_t computed) {
  ojson o = ojson::object();
  for (const TermField& f : term_fields(t))
    if (computed & f.bit) o[f.name] = f.value;
  return o;
}

static ojson mass_json(const TargetMassRecord& m) {
  ojson axes = ojson::array();
  for (const Vec3& a : m.principal_axes) axes.push_back(vec(a));
  return {{"volume", m.volume},
          {"mass", m.mass},
          {"density", m.density},
          {"centre_of_mass", vec(m.centre_of_mass)},
          {"inertia", m.inertia},
          {"principal_moments", m.principal_moments},
          {"principal_axes", axes}};
}

std::string encode_grasps_json(const GraspsDocument& d) {
  ojson j;
  j["format_version"] = 1;
  j["engine"] = {{"name", "graspmap"}, {"version", d.version}, {"backend", d.backend}, {"threads", d.threads}};
  if (!d.grid_layout.empty())
    j["engine"]["grid"] = {{"layout", d.grid_layout},
                           {"bytes", d.grid_bytes},
                           {"dense_need_bytes", d.dense_need},
                           {"sparse_need_bytes", d.sparse_need},
                           {"memory_budget_bytes", d.budget}};
  j["run"] = {{"command", d.command}, {"input_sha256", d.input_sha256}};
  j["target"] = {{"source", d.source},     {"reader", d.reader},           {"resolution", d.leaf},
                 {"occupied_voxels", d.occupied}, {"surface_voxels", d.surface}};
  if (d.mass_properties) j["target"]["mass_properties"] = mass_json(*d.mass_properties);
  ojson np = ojson::object();
  for (const auto& kv : d.normal_params) np[kv.first] = kv.second;
  j["normals"] = {{"estimator", d.normal_estimator}, {"params", np}};
  ojson body = ojson::array();
  for (const Box& b : d.gripper.body) body.push_back({{"min", vec(b.lo)}, {"max", vec(b.hi)}});
  j["gripper"] = {{"name", d.gripper.name},   {"source", d.gripper.source}, {"width", d.gripper.width},
                  {"depth", d.gripper.depth}, {"thickness", d.gripper.thickness}, {"body", body}};
  ojson params = ojson::object();
  for (const auto& kv : d.params) params[kv.first] = kv.second;
  j["metric"] = {{"name", d.metric}, {"id", d.metric_id}, {"params", params}};
  j["rolls"] = d.rolls;
  j["standoff"] = d.standoff;
  if (!d.depths.empty()) j["depths"] = d.depths;
  j["nms_radius"] = d.nms_radius;
  j["top_k"] = d.top_k;
  j["candidates_evaluated"] = d.candidates;
  if (d.approach_clearance > 0)
    j["approach_corridor"] = {{"clearance", d.approach_clearance}, {"candidates_failed", d.corridor_failed}};
  if (d.filters.cone || d.filters.reach) {
    const CandidateFiltersRecord& f = d.filters;
    ojson o = ojson::object();
    if (f.cone)
      o["approach_cone"] = {{"axis", vec(f.cone_axis)}, {"degrees", f.cone_deg}, {"candidates_filtered", f.cone_filtered}};
    if (f.reach)
      o["reach"] = {{"centre", vec(f.reach_centre)}, {"radius", f.reach_radius}, {"candidates_filtered", f.reach_filtered}};
    o["candidates_filtered"] = f.filtered;
    j["candidate_filters"] = o;
  }
  if (d.local) j["local"] = {{"at", vec(d.at)}};
  j["seconds"] = {{"load", d.s_load}, {"prepare", d.s_prepare}, {"score", d.s_score}, {"write", d.s_write}};
  ojson gs = ojson::array();
  for (const GraspRecord& g : d.grasps) {
    gs.push_back({{"rank", g.rank},
                  {"score", g.score},
                  {"voxel", {g.voxel.i, g.voxel.j, g.voxel.k}},
                  {"position", vec(g.frame.o)},
                  {"approach", vec(g.frame.y)},
                  {"closing", vec(g.frame.x)},
                  {"binormal", vec(g.frame.z)},
                  {"quaternion_wxyz", g.quaternion_wxyz},
                  {"roll_index", g.roll_index},
                  {"roll_deg", g.roll_deg},
                  {"terms", terms_json(g.terms, d.computed_terms)}});
    if (g.fragile >= 0) gs.back()["terms"]["fragile"] = g.fragile == 1;
    if (g.corridor_collisions >= 0) gs.back()["terms"]["corridor_collisions"] = g.corridor_collisions;
    for (size_t t = 0; t < g.metric_terms.size() && t < d.metric_term_names.size(); ++t)
      if (std::isfinite(g.metric_terms[t])) gs.back()["terms"][d.metric_term_names[t]] = g.metric_terms[t];
    if (!g.material.empty()) gs.back()["material"] = g.material;
    if (d.mass_properties) gs.back()["com_distance"] = g.com_distance;
    if (g.p_success >= 0) gs.back()["p_success"] = g.p_success;
    if (!std::isnan(g.standoff)) gs.back()["standoff"] = g.standoff;
  }
  j["grasps"] = gs;
  return j.dump(2) + "\n";
}

void write_grasps_json(const std::string& path, const GraspsDocument& d) {
  write_file_atomically(path, encode_grasps_json(d));
}

}  // namespace graspmap::io
