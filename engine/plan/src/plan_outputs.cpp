#include "graspmap/plan/plan_outputs.hpp"

#include <cmath>

#include "graspmap/core/text.hpp"
#include "graspmap/normals.hpp"
#include "graspmap/plan/mass_summary.hpp"
#include "graspmap/pose.hpp"

namespace graspmap {

using namespace graspmap::io;

namespace {

TargetMassRecord mass_record(const MassProperties& m, const PlanRequest& q) {
  TargetMassRecord r;
  r.volume = m.volume;
  r.mass = m.mass;
  r.density = q.mass ? m.mass / m.volume : q.density;
  r.centre_of_mass = m.centre_of_mass;
  for (size_t i = 0; i < 9; ++i) r.inertia[i] = m.inertia[i / 3][i % 3] + 0.0;  // + 0.0: a zero product of inertia is 0, not -0
  const PrincipalInertia p = principal_inertia(m);
  r.principal_moments = p.moments;
  r.principal_axes = p.axes;
  return r;
}

}  // namespace

// The corridor's clearance and failures, and the filters with their counts.
void put_corridor_and_filters(GraspsDocument& d, const PlanRequest& q, const PlanResult& result) {
  if (!result.corridor.empty()) {
    d.approach_clearance = q.approach_clearance;
    for (uint32_t n : result.corridor) d.corridor_failed += n > 0;
  }
  const FilterCounts& n = result.prepared->filtered;
  CandidateFiltersRecord& f = d.filters;
  if (q.filters.cone) {
    f.cone = true;
    f.cone_axis = q.filters.cone->axis;
    f.cone_deg = q.filters.cone->degrees;
    f.cone_filtered = n.cone;
  }
  if (q.filters.reach) {
    f.reach = true;
    f.reach_centre = q.filters.reach->centre;
    f.reach_radius = q.filters.reach->radius;
    f.reach_filtered = n.reach;
  }
  f.filtered = n.either;
}

GraspsDocument plan_document(const PlanResult& result, const PlanRequest& q, size_t metric,
                             const PlanOutputContext& context) {
  const PreparedPlan& job = *result.prepared;
  const SelectedMetric& m = job.metrics[metric];
  const SweepResult& r = result.sweep;
  GraspsDocument d;
  d.version = GRASPMAP_VERSION;
  d.threads = r.threads;
  for (uint32_t t = 0; t < m.api->term_count; ++t) d.metric_term_names.push_back(m.api->term_names[t]);
  d.backend = plan_backend_name(q.backend);
  const LayoutPlan& L = job.target.layout;
  d.grid_layout = layout_name(job.target.grid.layout());
  d.grid_bytes = job.target.grid.bytes();
  d.dense_need = L.dense_need;
  d.sparse_need = L.sparse_need;
  d.budget = L.budget;
  d.command = context.command;
  d.input_sha256 = job.input_sha256;
  d.source = job.target.source;
  d.reader = job.target.reader;
  d.leaf = job.target.leaf;
  d.occupied = job.target.occupied;
  d.surface = job.target.surface.voxels.size();
  d.normal_estimator = normal_estimator_name();
  NormalParams np;
  np.radius = q.normal_radius;
  d.normal_params = normal_estimator_params(np);
  d.gripper = job.gripper;
  d.metric = m.name;
  d.metric_id = m.id;
  d.params = m.params();
  d.rolls = q.rolls;
  d.standoff = q.standoff;
  d.depths = r.depths;
  d.nms_radius = job.nms_radius;
  d.top_k = q.top;
  d.candidates = r.candidates();
  d.s_load = job.target.seconds_load;
  d.s_prepare = job.target.seconds_prepare;
  d.s_score = r.seconds;
  d.mass_properties = mass_record(job.mass, q);
  d.computed_terms = computed_terms(job.setup);
  put_corridor_and_filters(d, q, result);
  return d;
}

GraspRecord grasp_record(const PlanResult& result, size_t metric, const RankedGrasp& best) {
  const PreparedPlan& job = *result.prepared;
  const SweepResult& r = result.sweep;
  const std::vector<double>& scores = r.scores[metric];
  const uint64_t c = best.candidate;
  GraspRecord g;
  if (const uint32_t n = job.metrics[metric].api->term_count) {
    const double* t = r.metric_terms[metric].data() + c * n;
    g.metric_terms.assign(t, t + n);
  }
  g.rank = best.rank;
  g.score = scores[c];
  g.voxel = job.target.surface.voxels[r.voxels[c / r.rolls]];
  g.frame = best.frame;
  g.quaternion_wxyz = frame_quaternion(best.frame);
  g.roll_index = uint32_t(c % r.rolls);
  g.roll_deg = roll_degrees(g.roll_index, r.rolls);
  g.terms = r.terms_of(metric, c);
  if (!result.fragile.empty()) g.fragile = result.fragile_at(metric, c);
  if (!r.depths.empty()) g.standoff = best.standoff;
  if (!result.corridor.empty()) g.corridor_collisions = result.corridor[c];
  g.com_distance = closing_line_distance(job.mass.centre_of_mass, best.frame, job.gripper);
  return g;
}

MapPlyData map_document(const PlanResult& result, const PlanRequest& q, size_t metric) {
  const PreparedPlan& job = *result.prepared;
  const SelectedMetric& m = job.metrics[metric];
  const SweepResult& r = result.sweep;
  const MapValues& mv = result.metrics[metric].map;
  MapPlyData d;
  d.leaf = job.target.leaf;
  d.rolls = r.rolls;
  d.voxels.reserve(r.voxels.size());
  d.normals.reserve(r.voxels.size());
  for (uint32_t si : r.voxels) {
    d.voxels.push_back(job.target.surface.voxels[si]);
    d.normals.push_back(job.target.surface.normals[si]);
  }
  if (!job.target.surface_label.empty()) {
    d.label_names = job.target.label_names;
    for (uint32_t si : r.voxels) d.label.push_back(job.target.surface_label[si]);
  }
  d.value = mv.value;
  d.best_roll = mv.best_roll;
  d.roll_scores = r.scores[metric];
  if (!r.depths.empty())
    for (size_t v = 0; v < mv.value.size(); ++v) d.best_depth.push_back(r.standoff_of(metric, v * r.rolls + mv.best_roll[v]));
  d.fragile = result.fragile_voxel;
  if (!result.corridor.empty())
    for (uint32_t n : result.corridor) d.corridor_failed.push_back(n > 0);
  d.has_filters = !q.filters.empty();
  for (size_t f = 0; f < job.filtered_voxels.size(); ++f) {
    d.filtered_voxels.push_back(job.target.surface.voxels[job.filtered_voxels[f]]);
    d.filtered_normals.push_back(job.target.surface.normals[job.filtered_voxels[f]]);
  }
  d.filtered_by = job.filtered_by;
  auto& c = d.comments;
  c.push_back({"metric", m.name});
  c.push_back({"metric_id", std::to_string(m.id)});
  c.push_back({"resolution", exact_text(job.target.leaf)});
  for (const auto& kv : m.params()) c.push_back({kv.first, exact_text(kv.second)});
  c.push_back({"gripper", job.gripper.name});
  c.push_back({"gripper_width", exact_text(job.gripper.width)});
  c.push_back({"gripper_depth", exact_text(job.gripper.depth)});
  c.push_back({"gripper_thickness", exact_text(job.gripper.thickness)});
  c.push_back({"rolls", std::to_string(r.rolls)});
  c.push_back({"standoff", exact_text(q.standoff)});
  if (!r.depths.empty()) {
    std::string list;
    for (double s : r.depths) list += (list.empty() ? "" : ",") + exact_text(s);
    c.push_back({"depths", list});
  }
  c.push_back({"nms_radius", exact_text(job.nms_radius)});
  c.push_back({"normal_estimator", normal_estimator_name()});
  NormalParams np;
  np.radius = q.normal_radius;
  for (const auto& kv : normal_estimator_params(np)) c.push_back({"normal_" + kv.first, exact_text(kv.second)});
  c.push_back({"source", job.target.source});
  c.push_back({"colormap", "viridis"});
  return d;
}

std::string metric_folder(const PlanResult& result, const std::string& folder, size_t m) {
  const std::vector<SelectedMetric>& metrics = result.prepared->metrics;
  return metrics.size() > 1 ? folder + "/" + metrics[m].name : folder;
}

std::vector<GraspsDocument> export_plan(const PlanResult& result, const PlanRequest& request,
                                        const PlanOutputContext& context,
                                        const std::vector<const LoadedPlugin*>& exporters, const std::string& folder,
                                        PendingOutputs& pending) {
  std::vector<GraspsDocument> docs;
  for (size_t m = 0; m < result.prepared->metrics.size(); ++m) {
    const std::string dir = metric_folder(result, folder, m);
    make_output_dirs(dir);
    GraspsDocument doc = plan_document(result, request, m, context);
    std::vector<uint32_t> grasp_map_index;
    for (const RankedGrasp& g : result.metrics[m].grasps) {
      doc.grasps.push_back(grasp_record(result, m, g));
      grasp_map_index.push_back(uint32_t(g.candidate / result.sweep.rolls));
    }
    MapPlyData ply = map_document(result, request, m);
    if (!context.curves.empty()) {
      const CalibrationCurve& curve = *context.curves[m];
      ply.p_success = success_probabilities(curve, ply.value);
      for (GraspRecord& g : doc.grasps) g.p_success = sim::calibrated_probability(curve.steps, g.score);
    }
    run_exporters(exporters, doc, ply, grasp_map_index, dir, pending);
    docs.push_back(std::move(doc));
  }
  return docs;
}

std::vector<GraspsDocument> write_local_outputs(const PlanResult& result, const PlanRequest& request,
                                                const PlanOutputContext& context, const std::string& folder) {
  std::vector<GraspsDocument> docs;
  for (size_t m = 0; m < result.prepared->metrics.size(); ++m) {
    const std::string dir = metric_folder(result, folder, m);
    make_output_dirs(dir);
    GraspsDocument doc = plan_document(result, request, m, context);
    doc.local = true;
    doc.at = *request.at;
    for (const RankedGrasp& g : result.metrics[m].grasps) doc.grasps.push_back(grasp_record(result, m, g));
    write_grasps_json(dir + "/grasps.json", doc);
    docs.push_back(std::move(doc));
  }
  return docs;
}

}  // namespace graspmap
