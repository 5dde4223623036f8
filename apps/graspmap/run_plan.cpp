// `graspmap plan` and `graspmap local`: sweep, then one set of outputs per metric.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>

#include "graspmap/backends/mpi/ranks.hpp"
#include "graspmap/core/cancel.hpp"
#include "graspmap/io/grasps_json.hpp"
#include "graspmap/io/map_ply.hpp"
#include "graspmap/core/text.hpp"
#include "graspmap/plan/mass_summary.hpp"
#include "graspmap/plan/calibration.hpp"
#include "graspmap/plan/plan.hpp"
#include "graspmap/plan/plan_refused.hpp"
#include "graspmap/pose.hpp"
#include "error_text.hpp"
#include "export.hpp"
#include "progress.hpp"
#include "request.hpp"

namespace graspmap::app {

using namespace graspmap::io;

namespace {

TargetMassRecord mass_record(const MassProperties& m, const RunOptions& o) {
  TargetMassRecord r;
  r.volume = m.volume;
  r.mass = m.mass;
  r.density = std::isnan(o.mass) ? o.density : m.mass / m.volume;
  r.centre_of_mass = m.centre_of_mass;
  for (size_t i = 0; i < 9; ++i) r.inertia[i] = m.inertia[i / 3][i % 3] + 0.0;  // + 0.0: a zero product of inertia is 0, not -0
  const PrincipalInertia p = principal_inertia(m);
  r.principal_moments = p.moments;
  r.principal_axes = p.axes;
  return r;
}

GraspsDocument base_document(const PreparedPlan& job, const RunOptions& o, const SelectedMetric& m,
                             const SweepResult& r) {
  GraspsDocument d;
  d.version = GRASPMAP_VERSION;
  d.threads = r.threads;
  for (uint32_t t = 0; t < m.api->term_count; ++t) d.metric_term_names.push_back(m.api->term_names[t]);
  d.backend = o.backend;
  const LayoutPlan& L = job.target.layout;
  d.grid_layout = layout_name(job.target.grid.layout());
  d.grid_bytes = job.target.grid.bytes();
  d.dense_need = L.dense_need;
  d.sparse_need = L.sparse_need;
  d.budget = L.budget;
  d.command = o.command;
  d.input_sha256 = job.input_sha256;
  d.source = job.target.source;
  d.reader = job.target.reader;
  d.leaf = job.target.leaf;
  d.occupied = job.target.occupied;
  d.surface = job.target.surface.voxels.size();
  d.normal_estimator = normal_estimator_name();
  NormalParams np;
  np.radius = o.normal_radius;
  d.normal_params = normal_estimator_params(np);
  d.gripper = job.gripper;
  d.metric = m.name;
  d.metric_id = m.id;
  d.params = m.params();
  d.rolls = o.rolls;
  d.standoff = o.standoff;
  d.nms_radius = job.nms_radius;
  d.top_k = o.top;
  d.candidates = r.candidates();
  d.s_load = job.target.seconds_load;
  d.s_prepare = job.target.seconds_prepare;
  d.s_score = r.seconds;
  d.mass_properties = mass_record(job.mass, o);
  return d;
}

GraspRecord record_of(const PreparedPlan& job, const SweepResult& r, size_t metric,
                      const std::vector<uint8_t>& fragile, const RankedGrasp& best) {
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
  g.terms = r.terms[c];
  if (!fragile.empty()) g.fragile = fragile[c];
  g.com_distance = closing_line_distance(job.mass.centre_of_mass, best.frame, job.gripper);
  return g;
}

MapPlyData map_data(const PreparedPlan& job, const RunOptions& o, const SelectedMetric& m,
                    const SweepResult& r, const std::vector<double>& scores, const MapValues& mv) {
  MapPlyData d;
  d.leaf = job.target.leaf;
  d.rolls = r.rolls;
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
  d.roll_scores = scores;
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
  c.push_back({"standoff", exact_text(o.standoff)});
  c.push_back({"nms_radius", exact_text(job.nms_radius)});
  c.push_back({"normal_estimator", normal_estimator_name()});
  NormalParams np;
  np.radius = o.normal_radius;
  for (const auto& kv : normal_estimator_params(np)) c.push_back({"normal_" + kv.first, exact_text(kv.second)});
  c.push_back({"source", job.target.source});
  c.push_back({"colormap", "viridis"});
  return d;
}

void print_sweep_notes(const SweepResult& r, bool quiet) {
  if (quiet) return;
  if (!r.device.empty()) std::fprintf(stderr, "graspmap: device %s\n", r.device.c_str());
  for (const std::string& n : r.notes) std::fprintf(stderr, "graspmap: note: %s\n", n.c_str());
}

// The progress bar of one sweep: made when the sweep starts.
std::function<void(uint64_t, uint64_t)> progress_to(std::optional<ProgressBar>& bar) {
  return [&bar](uint64_t done, uint64_t total) {
    if (bar) bar->update(done, total);
  };
}

// on_all_ranks (ranks.hpp) for the command: a failed phase leaves no
// temporaries, and rank 0 says why once.
int on_every_rank(const std::function<void()>& phase) {
  const PhaseOutcome out = on_all_ranks(phase, error_line);
  if (out.status < 0) return out.status;
  io::remove_pending_temporaries();
  if (mpi_root()) {
    if (out.status == 3)
      std::fprintf(stderr, "graspmap: interrupted; no output was written\n");
    else
      std::fprintf(stderr, "graspmap: error: %s\n", out.error.c_str());
  }
  return out.status;
}

void print_plan_summary(const PreparedPlan& job, const SweepResult& r, const RunOptions& o) {
  std::printf("target   %s (reader %s), leaf %s m, %llu occupied, %zu surface voxels\n", job.target.source.c_str(),
              job.target.reader.c_str(), number_text(job.target.leaf).c_str(), (unsigned long long)job.target.occupied,
              job.target.surface.voxels.size());
  std::printf("gripper  %s (W %s, D %s, T %s m), %u rolls%s\n", job.gripper.name.c_str(),
              number_text(job.gripper.width).c_str(), number_text(job.gripper.depth).c_str(),
              number_text(job.gripper.thickness).c_str(), o.rolls,
              job.gripper_model.empty() ? "" : ("; " + job.gripper_model).c_str());
  std::printf("scored   %llu candidates in %.3f s on %d threads: %.0f candidates/s (%.0f per thread)\n",
              (unsigned long long)r.candidates(), r.seconds, r.threads,
              r.seconds > 0 ? double(r.candidates()) / r.seconds : 0.0,
              r.seconds > 0 ? double(r.candidates()) / r.seconds / r.threads : 0.0);
  if (std::string ranks = ranks_summary(); !ranks.empty()) std::printf("%s\n", ranks.c_str());
}

// Only in runs with --fragile: what it marked and what it ruled out.
void print_fragile_summary(const Grid& fragile, const PlanResult& result) {
  uint64_t ruled_out = 0;
  for (uint8_t f : result.fragile) ruled_out += f;
  std::printf("fragile  %llu voxels; %llu of %llu candidates touch them and score 0\n",
              (unsigned long long)fragile.count_all(), (unsigned long long)ruled_out,
              (unsigned long long)result.fragile.size());
}

// --calibration: each metric's curve under the run's gripper, refused before
// the sweep when the file lacks one; empty without the flag.
std::vector<const CalibrationCurve*> calibration_curves(const std::optional<Calibration>& cal, const RunOptions& o,
                                                        const PreparedPlan& job) {
  std::vector<const CalibrationCurve*> curves;
  if (cal)
    for (const SelectedMetric& m : job.metrics)
      curves.push_back(&require_curve(*cal, o.calibration, m.name, job.gripper.name));
  return curves;
}

}  // namespace

int run_plan(const RunOptions& o) {
  // --backend mpi (ranks.hpp): every rank prepares the target, then scores its
  // block of the candidate voxels; an error or interrupt on any rank ends all
  // of them after that phase, reported once by rank 0, which alone gathers
  // and writes. Without MPI the phases just run.
  RunOptions ro = o;
  if (!mpi_root()) ro.quiet = true;  // only rank 0 prints
  CommandObserver observer(ro.quiet);
  std::optional<ProgressBar> bar;
  std::unique_ptr<Planner> planner;
  SweepResult r;
  std::optional<Calibration> cal;
  std::vector<const CalibrationCurve*> curves;
  int status = on_every_rank([&] {
    start_run(ro);
    if (!ro.calibration.empty()) cal = read_calibration(ro.calibration);
    PlanRequest request = plan_request(ro, true);
    request.guard_resources = mpi_root();  // rank 0 holds every candidate and writes every file
    PlanHooks hooks = command_hooks(observer);
    hooks.progress = progress_to(bar);
    planner = std::make_unique<Planner>(std::move(request), std::move(hooks));
    planner->prepare();
    curves = calibration_curves(cal, ro, planner->prepared());
  });
  if (status < 0)
    status = on_every_rank([&] {
      bar.emplace(!ro.quiet && isatty(2));
      r = planner->sweep(my_block(planner->prepared().candidates));
      print_sweep_notes(r, ro.quiet);
      if (r.cancelled || interrupted()) throw Interrupted();  // exit 3, no output written
    });
  if (status >= 0) return status;
  gather_blocks(r, planner->prepared().candidates);
  if (!mpi_root()) return 0;
  const PlanResult result = std::move(*planner).finish(std::move(r));
  const PreparedPlan& job = *result.prepared;
  if (!o.quiet) print_plan_summary(job, result.sweep, o);
  if (!o.quiet && job.fragile) print_fragile_summary(*job.fragile, result);
  std::vector<const LoadedPlugin*> exporters = select_exporters(*job.plugins, o.formats);
  PendingOutputs pending;
  for (size_t m = 0; m < job.metrics.size(); ++m) {
    const SelectedMetric& met = job.metrics[m];
    const std::vector<double>& scores = result.sweep.scores[m];
    const std::string dir = job.metrics.size() > 1 ? o.out + "/" + met.name : o.out;
    make_output_dirs(dir);
    GraspsDocument doc = base_document(job, o, met, result.sweep);
    doc.computed_terms = computed_terms(job.setup);
    std::vector<uint32_t> grasp_map_index;
    for (const RankedGrasp& g : result.metrics[m].grasps) {
      doc.grasps.push_back(record_of(job, result.sweep, m, result.fragile, g));
      grasp_map_index.push_back(uint32_t(g.candidate / result.sweep.rolls));
    }
    MapPlyData ply = map_data(job, o, met, result.sweep, scores, result.metrics[m].map);
    ply.fragile = result.fragile_voxel;
    if (!curves.empty()) {
      ply.p_success = success_probabilities(*curves[m], ply.value);
      for (GraspRecord& g : doc.grasps) g.p_success = sim::calibrated_probability(curves[m]->steps, g.score);
    }
    run_exporters(exporters, doc, ply, grasp_map_index, dir, pending);
    if (!o.quiet) {
      size_t positive = 0;
      for (double v : ply.value) positive += v > 0;
      std::printf("\nmetric   %s (%d): %zu of %zu mapped voxels score above 0; best grasps\n", met.name.c_str(),
                  met.id, positive, ply.value.size());
      std::printf("  rank  score     position (m)                        roll\n");
      for (const GraspRecord& g : doc.grasps)
        std::printf("  %4u  %.6f  (%9.4f, %9.4f, %9.4f)  %6.1f deg%s\n", g.rank, g.score, g.frame.o.x,
                    g.frame.o.y, g.frame.o.z, g.roll_deg,
                    g.p_success >= 0 ? ("  p_success " + number_text(g.p_success)).c_str() : "");
      if (doc.grasps.empty()) std::printf("  (no candidate scored above 0)\n");
    }
  }
  // Every file of every exporter and metric at once: an exporter's failure or
  // an interrupt before this point leaves all the old files in place.
  if (interrupted()) {
    std::fprintf(stderr, "graspmap: interrupted; no output was written\n");
    return 3;
  }
  pending.commit_all();
  if (!o.quiet) {
    std::printf("\nwrote\n");
    for (const ExportedFile& f : pending.files()) std::printf("  %-5s %s\n", f.format.c_str(), f.path.c_str());
  }
  return 0;
}

namespace {

// The facade's refusals of the point, worded with the command's --at.
void prepare_at_point(Planner& planner, const RunOptions& o, const std::string& at_text) {
  try {
    planner.prepare();
  } catch (const PointOutsideGrid& e) {
    throw std::runtime_error("local: " + at_text + " lies outside the target's grid [" + number_text(e.lo.x) + ", " +
                             number_text(e.hi.x) + "] x [" + number_text(e.lo.y) + ", " + number_text(e.hi.y) +
                             "] x [" + number_text(e.lo.z) + ", " + number_text(e.hi.z) +
                             "] m (its occupied voxels grown by the gripper's margin); give a point on or near "
                             "the target (see `graspmap info`)");
  } catch (const PointNotOnSurface& e) {
    const Vec3& c = e.nearest;
    throw std::runtime_error("the point (" + number_text(o.at[0]) + ", " + number_text(o.at[1]) + ", " +
                             number_text(o.at[2]) + ") is not in a surface voxel; the nearest surface voxel's centre is (" +
                             exact_text(c.x) + ", " + exact_text(c.y) + ", " + exact_text(c.z) + ")");
  }
}

void print_local(const GraspsDocument& doc, const Index3& v, const std::string& metric, const std::string& dir) {
  std::printf("local analysis of voxel (%d, %d, %d), metric %s\n", v.i, v.j, v.k, metric.c_str());
  std::printf("  roll    score     rank  region occ/total  collisions  hits L/R  with normal\n");
  // A term the run did not compute is "-", never 0.
  auto term = [&](uint32_t bit, uint32_t value) { return doc.computed_terms & bit ? std::to_string(value) : "-"; };
  for (const GraspRecord& g : doc.grasps)
    std::printf("  %5.1f  %.6f  %4u  %6s/%-6s  %10s  %4s/%-4s %6s\n", g.roll_deg, g.score, g.rank,
                term(GM_TERM_REGION_OCCUPIED, g.terms.region_occupied).c_str(),
                term(GM_TERM_REGION_TOTAL, g.terms.region_total).c_str(),
                term(GM_TERM_COLLISIONS, g.terms.collisions).c_str(),
                term(GM_TERM_HITS_LEFT, g.terms.hits_left).c_str(),
                term(GM_TERM_HITS_RIGHT, g.terms.hits_right).c_str(),
                term(GM_TERM_HITS_WITH_NORMAL, g.terms.hits_with_normal).c_str());
  std::printf("  wrote %s/grasps.json\n", dir.c_str());
}

}  // namespace

int run_local(const RunOptions& o) {
  if (o.backend == "mpi")
    throw std::runtime_error("--backend mpi is for plan: local scores the rolls of one voxel; use --backend cpu");
  const std::string at_text = "--at " + number_text(o.at[0]) + " " + number_text(o.at[1]) + " " + number_text(o.at[2]);
  for (double x : o.at)
    if (!std::isfinite(x))
      throw std::runtime_error("local: " + at_text + " is not a finite point; give X Y Z in metres, on or near the target");
  start_run(o);
  CommandObserver observer(o.quiet);
  std::optional<ProgressBar> bar;
  PlanHooks hooks = command_hooks(observer);
  hooks.progress = progress_to(bar);
  Planner planner(plan_request(o, true), std::move(hooks));
  prepare_at_point(planner, o, at_text);
  bar.emplace(!o.quiet && isatty(2));
  SweepResult r = planner.sweep(planner.prepared().candidates);
  print_sweep_notes(r, o.quiet);
  if (r.cancelled || interrupted()) {
    std::fprintf(stderr, "graspmap: interrupted; no output was written\n");
    return 3;
  }
  const PlanResult result = std::move(planner).finish(std::move(r));
  const PreparedPlan& job = *result.prepared;
  const Index3 v = job.target.surface.voxels[job.candidates.at(0)];
  for (size_t m = 0; m < job.metrics.size(); ++m) {
    const SelectedMetric& met = job.metrics[m];
    const std::string dir = job.metrics.size() > 1 ? o.out + "/" + met.name : o.out;
    make_output_dirs(dir);
    GraspsDocument doc = base_document(job, o, met, result.sweep);
    doc.computed_terms = computed_terms(job.setup);
    doc.local = true;
    doc.at = {o.at[0], o.at[1], o.at[2]};
    for (const RankedGrasp& g : result.metrics[m].grasps)
      doc.grasps.push_back(record_of(job, result.sweep, m, result.fragile, g));
    write_grasps_json(dir + "/grasps.json", doc);
    if (!o.quiet) print_local(doc, v, met.name, dir);
  }
  return 0;
}

}  // namespace graspmap::app
