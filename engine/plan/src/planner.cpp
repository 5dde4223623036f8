#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "graspmap/core/cancel.hpp"
#include "graspmap/core/memory_budget.hpp"
#include "graspmap/core/text.hpp"
#include "graspmap/corridor.hpp"
#include "graspmap/grid_moments.hpp"
#include "graspmap/plan/gripper_choice.hpp"
#include "graspmap/plan/mass_summary.hpp"
#include "graspmap/plan/plan.hpp"
#include "graspmap/resource_guard.hpp"
#include "plan_internal.hpp"

namespace graspmap {

namespace {

std::shared_ptr<const PluginRegistry> discover_plugins(const PlanRequest& q, PlanObserver* observer) {
  auto reg = std::make_shared<PluginRegistry>();
  reg->discover(q.plugin_dirs);
  if (observer)
    for (const PluginNote& n : reg->notes()) observer->plugin_refused(n);
  return reg;
}

Backend sweep_backend(PlanBackend b) {
  switch (b) {
    case PlanBackend::Reference: return Backend::Reference;
    case PlanBackend::Cuda: return Backend::Cuda;
    case PlanBackend::Cpu:
    case PlanBackend::Mpi: break;
  }
  return Backend::Cpu;
}

// The standoff farthest from the surface, either way: what the grid's
// margin must hold.
double farthest_standoff(const PlanRequest& q) {
  double s = q.standoff;
  for (double d : q.depths)
    if (std::fabs(d) > std::fabs(s)) s = d;
  return s;
}

// Plugins, metrics, the gripper (once, at the real leaf), the target read,
// its layout planned against the budget, then built with its surface and normals.
void load_and_prepare(PreparedPlan& p, const PlanRequest& q, const PlanHooks& hooks) {
  PlanObserver* seen = hooks.observer;
  p.plugins = hooks.plugins ? hooks.plugins : discover_plugins(q, seen);
  if (q.score) p.metrics = select_metrics(*p.plugins, q.metrics, q.params);
  plan_detail::check_depths(q.depths);

  const auto t0 = std::chrono::steady_clock::now();
  GripperChoice gripper = q.gripper_given ? GripperChoice(*q.gripper_given) : GripperChoice(q.gripper);
  LoadedTargets loaded = load_targets(*p.plugins, q.target, &gripper.region(), [seen](const std::string& why) {
    if (seen) seen->default_leaf_chosen(why);
  });
  VoxelSet set = std::move(loaded.set);
  throw_if_cancelled(hooks.cancel);
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  p.input_sha256 = loaded.sha256;

  p.gripper_model = gripper.model();
  p.gripper = std::move(gripper).at_leaf(set.leaf);
  for (const std::string& w : check_resolution(set.leaf, p.gripper))
    if (seen) seen->resolution_warning(w);
  // 32-bit probe counts, from the boxes and the leaf: refused before the
  // grid is planned, let alone built.
  if (q.score) check_probe_counts(p.gripper, set.leaf, metric_needs(p.metrics));
  // The layout, against the budget, before anything is allocated.
  // With an approach corridor the grid holds the swept boxes too, so that
  // every probe of the corridor stays inside it.
  const Gripper& reach = q.approach_clearance > 0 ? swept_back_gripper(p.gripper, q.approach_clearance) : p.gripper;
  LayoutPlan layout = plan_layout(set, grid_margin(reach, set.leaf, farthest_standoff(q)), q.layout, memory_budget_bytes());
  if (seen) seen->layout_planned(layout);
  // The voxels as sorted runs only where they are kept or compared with an
  // earlier plan's; the mass properties come from the grid's words.
  if (q.keep_voxels || q.earlier) {
    auto voxels = std::make_shared<const VoxelRuns>(set);
    if (q.earlier) p.changed = std::make_shared<const ChangedVoxels>(q.earlier->occupied, voxels->runs(), set.leaf);
    p.voxels = std::move(voxels);
  }
  const Index3 occupied_corner = bounds_of(set).lo;
  NormalParams np;
  np.radius = q.normal_radius;
  np.cancel = hooks.cancel;
  std::optional<NormalReuse> reuse;
  if (q.earlier) reuse = NormalReuse{p.changed.get(), &q.earlier->voxels, &q.earlier->normals};
  p.target = prepare_target(std::move(set), std::move(layout), np, q.threads, q.backend == PlanBackend::Cuda,
                            reuse ? &*reuse : nullptr);
  if (p.target.occupied > 0)
    p.mass = mass_properties(occupied_moments(p.target.grid, occupied_corner, q.threads), occupied_corner,
                             p.target.leaf, q.mass, q.density);
  p.target.source = loaded.source;
  p.target.reader = loaded.reader;
  p.target.seconds_load = load_s;
  p.nms_radius = std::isnan(q.nms_radius) ? p.gripper.width / 2 : q.nms_radius;
}

// The voxels to score (the region of interest, or the one at the point),
// the guards of the process that holds them all, the probes' set-up.
void choose_candidates(PreparedPlan& p, const PlanRequest& q) {
  if (q.at) {
    p.candidates = {plan_detail::surface_voxel_at(p.target, *q.at)};
  } else {
    p.candidates = plan_detail::voxels_in_roi(p.target, q.roi);
    plan_detail::apply_candidate_filters(p, q);
    if (q.guard_resources)
      guard_plan_resources(uint64_t(p.candidates.size()) * q.rolls * std::max<size_t>(1, q.depths.size()),
                           p.candidates.size(), q.rolls, q.top,
                           p.metrics.size(), q.output_folder);
  }
  p.setup = make_probe_setup(p.gripper, p.target.leaf, metric_needs(p.metrics));
  // A metric's own terms are kept for one standoff, not per depth.
  if (!q.depths.empty())
    for (const SelectedMetric& m : p.metrics)
      if (m.api->term_count)
        throw std::runtime_error("--depths with metric " + m.name + ": its own terms are kept at one standoff; "
                                 "plan it with --standoff, or leave it out of --metric");
  // The swept boxes' counts, refused before the sweep rather than after it.
  if (q.approach_clearance > 0) {
    try {
      check_probe_counts(swept_back_gripper(p.gripper, q.approach_clearance), p.target.leaf,
                         GM_NEEDS_REGION | GM_NEEDS_BODY);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("the approach corridor of " + number_text(q.approach_clearance) + " m: " + e.what());
    }
  }
}

}  // namespace

const char* plan_backend_name(PlanBackend b) {
  switch (b) {
    case PlanBackend::Cpu: return "cpu";
    case PlanBackend::Reference: return "reference";
    case PlanBackend::Cuda: return "cuda";
    case PlanBackend::Mpi: return "mpi";
  }
  return "?";
}

std::optional<PlanBackend> plan_backend_from_name(const std::string& name) {
  for (PlanBackend b : {PlanBackend::Cpu, PlanBackend::Reference, PlanBackend::Cuda, PlanBackend::Mpi})
    if (name == plan_backend_name(b)) return b;
  return std::nullopt;
}

Planner::Planner(PlanRequest request, PlanHooks hooks) : request_(std::move(request)), hooks_(std::move(hooks)) {}

void Planner::prepare() {
  auto p = std::make_unique<PreparedPlan>();
  load_and_prepare(*p, request_, hooks_);
  if (request_.score) choose_candidates(*p, request_);
  if (request_.score && !request_.fragile.empty())
    p->fragile = plan_detail::fragile_target_grid(p->target, request_.fragile, hooks_.observer);
  prepared_ = std::move(p);
}

SweepResult Planner::sweep(const std::vector<uint32_t>& voxels) const {
  const PlanRequest& q = request_;
  const PreparedPlan& p = *prepared_;
  SweepOptions so;
  // One voxel: every roll's terms are shown, not only the best grasps' (which
  // score above 0 and so are never settled by the score floor).
  so.exact_terms = q.at.has_value();
  so.rolls = q.rolls;
  so.standoff = q.standoff;
  so.depths = q.depths;
  so.threads = q.threads;
  so.backend = sweep_backend(q.backend);
  so.cancel = hooks_.cancel;
  so.progress = hooks_.progress;
  so.centre_of_mass = p.mass.centre_of_mass;
  so.radius_of_gyration = radius_of_gyration(p.mass);
  SweepResult r = run_sweep(p.target.grid, p.target.surface, p.setup, p.metrics, voxels, so);
  // What follows the sweep is serial (the maps, the best grasps, the files):
  // its threads are released rather than left to wait actively through it
  // (libgomp's default), where they only burn CPU; a later parallel region
  // starts them again.
  omp_pause_resource_all(omp_pause_soft);
  return r;
}

PlanResult Planner::finish(SweepResult sweep, CandidateMarks known) && {
  PlanResult out;
  out.sweep = std::move(sweep);
  if (prepared_->fragile) plan_detail::mark_fragile(*prepared_, request_, out, std::move(known.fragile));
  if (request_.approach_clearance > 0) plan_detail::mark_corridor(*prepared_, request_, out, std::move(known.corridor));
  if (request_.keep_depth_scores && !out.sweep.depths.empty()) out.depth_scores = out.sweep.scores;
  keep_best_depths(out.sweep);
  const SweepResult& r = out.sweep;
  for (size_t i = 0; i < r.scores.size(); ++i) {
    MetricResult m;
    m.map = reduce_map(r.scores[i], r.rolls);
    m.grasps = request_.at ? plan_detail::ranked_rolls(*prepared_, r, i)
                           : plan_detail::best_ranked(*prepared_, request_, r, i);
    out.metrics.push_back(std::move(m));
  }
  out.prepared = std::move(prepared_);
  return out;
}

PlanResult run_plan_request(PlanRequest request, PlanHooks hooks) {
  const std::atomic<bool>* cancel = hooks.cancel;
  Planner planner(std::move(request), std::move(hooks));
  planner.prepare();
  SweepResult r = planner.sweep(planner.prepared().candidates);
  if (r.cancelled || cancelled(cancel)) throw Interrupted();
  return std::move(planner).finish(std::move(r));
}

}  // namespace graspmap
