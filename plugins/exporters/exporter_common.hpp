// Shared by the built-in exporter plugins: errors into the host's buffer,
// writing through the host's gm_output_sink, and the run view turned back
// into the io/ codecs' structures. Header only: every exporter is its own
// module and keeps these symbols private.
#pragma once

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstring>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/io/grasps_json.hpp"
#include "graspmap/io/map_ply.hpp"
#include "graspmap/plugin_abi.h"
#include "../plugin_common.hpp"

namespace graspmap::exporters {

using plugins::put_error;

// Runs `body`, turning any exception into GM_ERROR and one line in `err`.
template <class F>
int guarded(const char* who, char* err, size_t err_len, F&& body) {
  try {
    body();
    return GM_OK;
  } catch (const std::exception& e) {
    put_error(err, err_len, std::string(who) + ": " + e.what());
  } catch (...) {
    put_error(err, err_len, std::string(who) + ": unexpected internal error");
  }
  return GM_ERROR;
}

inline void check_view(const gm_run_view* v) {
  if (!v || v->struct_size < sizeof(gm_run_view))
    throw std::runtime_error("the host's run view is older than this exporter; rebuild the exporter");
}

// One whole file through the sink.
// Opens output `name`; `write(data, size)` then appends to it.
inline std::function<void(const char*, size_t)> open_output(const gm_output_sink* out, const std::string& name) {
  char err[512] = {0};
  int f = out->open(out->host, name.c_str(), err, sizeof err);
  if (f < 0) throw std::runtime_error(err);
  return [out, f](const char* data, size_t size) {
    char e[512] = {0};
    if (out->write(out->host, f, data, size, e, sizeof e) != GM_OK) throw std::runtime_error(e);
  };
}

inline void write_output(const gm_output_sink* out, const std::string& name, const std::string& bytes) {
  open_output(out, name)(bytes.data(), bytes.size());
}

// Shortest decimal form that reads back to the same double.
inline std::string exact(double v) {
  char b[64];
  auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

inline Vec3 vec_of(const double* a) { return {a[0], a[1], a[2]}; }

// The run's source as the pictures and the viewer name it: each file of a
// ';'-joined list by its name, without the folders (an absolute path would
// fill a title line and say nothing the file name does not).
inline std::string source_name(const std::string& source) {
  std::string out;
  for (size_t at = 0; at <= source.size();) {
    size_t end = std::min(source.find(';', at), source.size());
    std::string part = source.substr(at, end - at);
    size_t slash = part.find_last_of('/');
    if (slash != std::string::npos && slash + 1 < part.size()) part.erase(0, slash + 1);
    out += (out.empty() ? "" : ";") + part;
    at = end + 1;
  }
  return out;
}

// True when the host's view carries per-voxel labels (and is new enough to).
inline bool has_labels(const gm_run_view* v) {
  return v->struct_size >= offsetof(gm_run_view, voxel_label) + sizeof(v->voxel_label) && v->label_count > 0 &&
         v->label_names && v->voxel_label;
}

// The GM_TERM_* bits of the terms the run computed; a host whose view ends
// before `terms_computed` computed every term.
inline uint32_t terms_computed(const gm_run_view* v) {
  return v->struct_size >= offsetof(gm_run_view, terms_computed) + sizeof(v->terms_computed) ? v->terms_computed
                                                                                              : uint32_t(GM_TERMS_ALL);
}

// The fragile flags of the map's voxels and of the grasps, or null: a run
// without fragile zones, or a host whose view ends before them.
inline const uint8_t* voxel_fragile(const gm_run_view* v) {
  return v->struct_size >= offsetof(gm_run_view, voxel_fragile) + sizeof(v->voxel_fragile) ? v->voxel_fragile
                                                                                            : nullptr;
}
inline const uint8_t* grasp_fragile(const gm_run_view* v) {
  return v->struct_size >= offsetof(gm_run_view, grasp_fragile) + sizeof(v->grasp_fragile) ? v->grasp_fragile
                                                                                            : nullptr;
}

// True when the host's view carries the target's mass properties.
inline bool has_mass_properties(const gm_run_view* v) {
  return v->struct_size >= offsetof(gm_run_view, grasp_com_distance) + sizeof(v->grasp_com_distance) &&
         v->mass_properties && v->grasp_com_distance;
}

inline io::TargetMassRecord mass_record_of(const gm_mass_properties& m) {
  io::TargetMassRecord r;
  r.volume = m.volume, r.mass = m.mass, r.density = m.density;
  r.centre_of_mass = vec_of(m.centre_of_mass);
  for (size_t i = 0; i < 9; ++i) r.inertia[i] = m.inertia[i];
  for (size_t a = 0; a < 3; ++a) {
    r.principal_moments[a] = m.principal_moments[a];
    r.principal_axes[a] = vec_of(m.principal_axes + 3 * a);
  }
  return r;
}

// True when the host's view carries calibrated probabilities.
inline bool has_p_success(const gm_run_view* v) {
  return v->struct_size >= offsetof(gm_run_view, grasp_p_success) + sizeof(v->grasp_p_success) && v->p_success &&
         v->grasp_p_success;
}

// Whether the host's view reaches `field` (a member appended to gm_run_view).
#define GM_VIEW_COVERS(v, field) ((v)->struct_size >= offsetof(gm_run_view, field) + sizeof((v)->field))

// Whether the run checked an approach corridor (false too for a host whose
// view ends before it).
inline bool has_corridor(const gm_run_view* v) {
  return GM_VIEW_COVERS(v, grasp_corridor_collisions) && v->approach_clearance > 0;
}

// The corridor count of each grasp, or null: a run without a corridor, or one without grasps.
inline const uint32_t* grasp_corridor(const gm_run_view* v) {
  return has_corridor(v) ? v->grasp_corridor_collisions : nullptr;
}

// The corridor and the candidate filters of the view, into d.
inline void put_corridor_and_filters(const gm_run_view* v, io::GraspsDocument& d) {
  if (has_corridor(v)) {
    d.approach_clearance = v->approach_clearance;
    d.corridor_failed = v->corridor_candidates_failed;
  }
  if (!GM_VIEW_COVERS(v, candidates_filtered)) return;
  io::CandidateFiltersRecord& f = d.filters;
  f.cone = v->has_approach_cone != 0;
  f.cone_axis = vec_of(v->approach_cone_axis);
  f.cone_deg = v->approach_cone_deg;
  f.cone_filtered = v->approach_cone_filtered;
  f.reach = v->has_reach != 0;
  f.reach_centre = vec_of(v->reach_centre);
  f.reach_radius = v->reach_radius;
  f.reach_filtered = v->reach_filtered;
  f.filtered = v->candidates_filtered;
}

// The corridor flags of the map's voxels and rolls, or null: a run without a
// corridor, or a host whose view ends before them.
inline const uint8_t* voxel_corridor_failed(const gm_run_view* v) {
  return GM_VIEW_COVERS(v, voxel_corridor_failed) && has_corridor(v) ? v->voxel_corridor_failed : nullptr;
}

// Whether the run was given a candidate filter (--approach-cone, --reach).
inline bool has_filters(const gm_run_view* v) {
  return GM_VIEW_COVERS(v, candidates_filtered) && (v->has_approach_cone || v->has_reach);
}

// Whether the view's grasps are a route's steps (graspmap route).
inline bool grasps_are_route(const gm_run_view* v) { return GM_VIEW_COVERS(v, grasps_are_route) && v->grasps_are_route; }

// The metric's own terms of the grasps (grasp-major), or null: a metric
// without terms, or a host whose view ends before them.
inline const double* grasp_metric_terms(const gm_run_view* v) {
  return v->struct_size >= offsetof(gm_run_view, grasp_metric_terms) + sizeof(v->grasp_metric_terms) &&
                 v->metric_term_count && v->metric_term_names
             ? v->grasp_metric_terms
             : nullptr;
}

// A grasp view's terms as the io/ codecs keep them.
inline ProbeTerms terms_of_view(const gm_grasp_view& g) {
  const gm_probes& t = g.terms;
  return {t.region_total, t.region_occupied, t.collisions, t.rays, t.hits, t.hits_left, t.hits_right,
          t.hits_with_normal};
}

// True when the host's view carries --depths.
inline bool has_depths(const gm_run_view* v) {
  return v->struct_size >= offsetof(gm_run_view, grasp_standoff) + sizeof(v->grasp_standoff) && v->depth_count &&
         v->depths && v->voxel_best_depth && v->grasp_standoff;
}

// The view's map as the map.ply writer reads it, pointing into the view.
inline io::MapPlyView map_view_of(const gm_run_view* v) {
  io::MapPlyView d;
  d.leaf = v->leaf;
  d.rolls = v->rolls;
  d.count = v->voxel_count;
  d.voxels = v->voxels;
  d.normals = v->normals;
  d.value = v->value;
  d.best_roll = v->best_roll;
  d.roll_scores = v->roll_scores;
  for (size_t i = 0; i < v->property_count; ++i) d.comments.push_back({v->properties[i].key, v->properties[i].value});
  if (has_labels(v)) {
    d.label_names.assign(v->label_names, v->label_names + v->label_count);
    d.label = v->voxel_label;
  }
  d.fragile = voxel_fragile(v);
  if (has_p_success(v)) d.p_success = v->p_success;
  if (has_depths(v)) d.best_depth = v->voxel_best_depth;
  d.corridor_failed = voxel_corridor_failed(v);
  d.has_filters = has_filters(v);
  if (GM_VIEW_COVERS(v, filtered_by) && v->filtered_voxel_count) {
    d.filtered_count = v->filtered_voxel_count;
    d.filtered_voxels = v->filtered_voxels;
    d.filtered_normals = v->filtered_normals;
    d.filtered_by = v->filtered_by;
  }
  return d;
}

inline io::GraspsDocument document_of(const gm_run_view* v) {
  io::GraspsDocument d;
  d.version = v->engine_version;
  d.backend = v->backend;
  d.threads = v->threads;
  if (v->grid_layout) {
    d.grid_layout = v->grid_layout;
    d.grid_bytes = v->grid_bytes;
    d.dense_need = v->grid_dense_need_bytes;
    d.sparse_need = v->grid_sparse_need_bytes;
    d.budget = v->memory_budget_bytes;
  }
  d.command.assign(v->command, v->command + v->command_count);
  d.input_sha256 = v->input_sha256;
  d.source = v->source;
  d.reader = v->reader;
  d.leaf = v->leaf;
  d.occupied = v->occupied_voxels;
  d.surface = v->surface_voxels;
  d.normal_estimator = v->normal_estimator;
  for (size_t i = 0; i < v->normal_param_count; ++i) d.normal_params[v->normal_params[i].name] = v->normal_params[i].value;
  d.gripper.name = v->gripper_name;
  d.gripper.source = v->gripper_source;
  d.gripper.width = v->gripper_width;
  d.gripper.depth = v->gripper_depth;
  d.gripper.thickness = v->gripper_thickness;
  for (size_t i = 0; i < v->gripper_body_count; ++i)
    d.gripper.body.push_back({vec_of(v->gripper_body[i].min), vec_of(v->gripper_body[i].max)});
  d.metric = v->metric_name;
  d.metric_id = v->metric_id;
  for (size_t i = 0; i < v->metric_param_count; ++i) d.params.push_back({v->metric_params[i].name, v->metric_params[i].value});
  d.rolls = v->rolls;
  d.standoff = v->standoff;
  if (has_depths(v)) d.depths.assign(v->depths, v->depths + v->depth_count);
  d.nms_radius = v->nms_radius;
  d.top_k = v->top_k;
  d.candidates = v->candidates_evaluated;
  d.s_load = v->seconds_load, d.s_prepare = v->seconds_prepare, d.s_score = v->seconds_score;
  d.s_write = v->seconds_write;
  d.computed_terms = terms_computed(v);
  if (grasp_metric_terms(v)) d.metric_term_names.assign(v->metric_term_names, v->metric_term_names + v->metric_term_count);
  const bool mass = has_mass_properties(v);
  if (mass) d.mass_properties = mass_record_of(*v->mass_properties);
  put_corridor_and_filters(v, d);
  for (size_t i = 0; i < v->grasp_count; ++i) {
    const gm_grasp_view& g = v->grasps[i];
    io::GraspRecord r;
    r.rank = g.rank;
    r.score = g.score;
    r.voxel = {g.voxel[0], g.voxel[1], g.voxel[2]};
    r.frame = {vec_of(g.position), vec_of(g.closing), vec_of(g.approach), vec_of(g.binormal)};
    for (int q = 0; q < 4; ++q) r.quaternion_wxyz[size_t(q)] = g.quaternion_wxyz[q];
    r.roll_index = g.roll_index;
    r.roll_deg = g.roll_deg;
    r.terms = terms_of_view(g);
    if (has_labels(v) && g.map_index < v->voxel_count && v->voxel_label[g.map_index] < v->label_count)
      r.material = v->label_names[v->voxel_label[g.map_index]];
    if (const uint8_t* f = grasp_fragile(v)) r.fragile = f[i];
    if (mass) r.com_distance = v->grasp_com_distance[i];
    if (has_p_success(v)) r.p_success = v->grasp_p_success[i];
    if (has_depths(v)) r.standoff = v->grasp_standoff[i];
    if (const uint32_t* c = grasp_corridor(v)) r.corridor_collisions = c[i];
    if (const double* t = grasp_metric_terms(v))
      r.metric_terms.assign(t + i * v->metric_term_count, t + (i + 1) * v->metric_term_count);
    d.grasps.push_back(r);
  }
  return d;
}

}  // namespace graspmap::exporters

// The library of one exporter: its table, registered by its one exported
// entry point (plugin_abi.h). FN takes export_run's arguments one by one.
#define GM_DEFINE_EXPORTER(NAME, FORMAT, FILES, DESCRIPTION, FN)                                          \
  namespace {                                                                                             \
  int export_entry(const gm_export_args* a) { return (FN)(a->run, a->out, a->err, a->err_len); }          \
  const gm_exporter kExporter = {sizeof(gm_exporter), NAME, DESCRIPTION, FORMAT, FILES, export_entry};    \
  int register_exporter(const gm_registrar* r) { return r->add_exporter(r->host, &kExporter); }           \
  const gm_plugin_library_info kExporterLibrary = {GM_ABI_VERSION, NAME, "1", register_exporter};         \
  GM_PLUGIN_MANIFEST(GM_MANIFEST_EXPORTER(NAME, FORMAT));                                                 \
  }                                                                                                       \
  extern "C" GM_PLUGIN_EXPORT const gm_plugin_library_info* graspmap_plugin_info(void) { return &kExporterLibrary; }
