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
#include "graspmap/plan/plan_outputs.hpp"
#include "graspmap/plan/plan_refused.hpp"
#include "graspmap/plan/update.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/plan/error_text.hpp"
#include "plan_files.hpp"
#include "progress.hpp"
#include "request.hpp"

namespace graspmap::app {

using namespace graspmap::io;

namespace {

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

void print_plan_summary(const PreparedPlan& job, const SweepResult& r, const RunOptions& o) {
  std::printf("target   %s (reader %s), leaf %s m, %llu occupied, %zu surface voxels\n", job.target.source.c_str(),
              job.target.reader.c_str(), number_text(job.target.leaf).c_str(), (unsigned long long)job.target.occupied,
              job.target.surface.voxels.size());
  std::printf("gripper  %s (W %s, D %s, T %s m), %u rolls%s\n", job.gripper.name.c_str(),
              number_text(job.gripper.width).c_str(), number_text(job.gripper.depth).c_str(),
              number_text(job.gripper.thickness).c_str(), o.rolls,
              job.gripper_model.empty() ? "" : ("; " + job.gripper_model).c_str());
  // With --depths each candidate is posed and scored once per depth.
  const uint64_t poses = r.candidates() * r.depth_blocks();
  const std::string at_depths =
      r.depths.empty() ? "" : " at " + std::to_string(r.depths.size()) + " depths (" + std::to_string(poses) + " poses)";
  std::printf("scored   %llu candidates%s in %.3f s on %d threads: %.0f %s/s (%.0f per thread)\n",
              (unsigned long long)r.candidates(), at_depths.c_str(), r.seconds, r.threads,
              r.seconds > 0 ? double(poses) / r.seconds : 0.0, r.depths.empty() ? "candidates" : "poses",
              r.seconds > 0 ? double(poses) / r.seconds / r.threads : 0.0);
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

// Only in runs with a corridor or a filter: what they ruled out.
void print_corridor_and_filters(const PlanResult& result, const RunOptions& o) {
  if (!result.corridor.empty()) {
    uint64_t blocked = 0;
    for (uint32_t n : result.corridor) blocked += n > 0;
    std::printf("corridor %s m behind the body; %llu of %llu candidates blocked and score 0\n",
                number_text(o.approach_clearance).c_str(), (unsigned long long)blocked,
                (unsigned long long)result.corridor.size());
  }
  const FilterCounts& f = result.prepared->filtered;
  if (!o.approach_cone.empty() || !o.reach.empty())
    std::printf("filters  %llu candidates not scored (outside the approach cone %llu, out of reach %llu)\n",
                (unsigned long long)f.either, (unsigned long long)f.cone, (unsigned long long)f.reach);
}

}  // namespace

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

int write_plan_outputs(const PlanResult& result, const PlanRequest& request, const RunOptions& o,
                       const std::vector<const CalibrationCurve*>& curves, const io::RunState* state,
                       const std::string& summary_note) {
  const PreparedPlan& job = *result.prepared;
  if (!o.quiet) print_plan_summary(job, result.sweep, o);
  if (!o.quiet && !summary_note.empty()) std::printf("%s\n", summary_note.c_str());
  if (!o.quiet && job.fragile) print_fragile_summary(*job.fragile, result);
  if (!o.quiet) print_corridor_and_filters(result, o);
  std::vector<const LoadedPlugin*> exporters = select_exporters(*job.plugins, o.formats);
  PendingOutputs pending;
  const std::vector<GraspsDocument> docs =
      export_plan(result, request, PlanOutputContext{o.command, curves}, exporters, o.out, pending);
  for (size_t m = 0; m < job.metrics.size() && !o.quiet; ++m) {
    const SelectedMetric& met = job.metrics[m];
    const GraspsDocument& doc = docs[m];
    const std::vector<double>& value = result.metrics[m].map.value;
    size_t positive = 0;
    for (double v : value) positive += v > 0;
    std::printf("\nmetric   %s (%d): %zu of %zu mapped voxels score above 0; best grasps\n", met.name.c_str(),
                met.id, positive, value.size());
    std::printf("  rank  score     position (m)                        roll\n");
    for (const GraspRecord& g : doc.grasps)
      std::printf("  %4u  %.6f  (%9.4f, %9.4f, %9.4f)  %6.1f deg%s%s\n", g.rank, g.score, g.frame.o.x,
                  g.frame.o.y, g.frame.o.z, g.roll_deg,
                  std::isnan(g.standoff) ? "" : ("  standoff " + number_text(g.standoff) + " m").c_str(),
                  g.p_success >= 0 ? ("  p_success " + number_text(g.p_success)).c_str() : "");
    if (doc.grasps.empty()) std::printf("  (no candidate scored above 0)\n");
  }
  // Every file of every exporter and metric at once: an exporter's failure or
  // an interrupt before this point leaves all the old files in place.
  if (state) {
    auto f = std::make_unique<io::AtomicFile>(o.out + "/" + io::kRunStateFile);
    const std::string bytes = io::encode_run_state(*state);
    f->write(bytes.data(), bytes.size());
    pending.add(std::move(f), {"state", o.out + "/" + io::kRunStateFile});
  }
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
    if (ro.state) check_state_request(request), request.keep_voxels = request.keep_depth_scores = true;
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
  const PlanRequest request = planner->request();
  const PlanResult result = std::move(*planner).finish(std::move(r));
  std::optional<io::RunState> state;
  if (o.state) state = run_state_of(result, request);
  return write_plan_outputs(result, request, o, curves, state ? &*state : nullptr, {});
}

namespace {

// The facade's refusals of the point, worded with the command's --at.
void prepare_at_point(Planner& planner) {
  try {
    planner.prepare();
  } catch (const PointOutsideGrid& e) {
    throw std::runtime_error(point_line(e, *planner.request().at));
  } catch (const PointNotOnSurface& e) {
    throw std::runtime_error(point_line(e, *planner.request().at));
  }
}

void print_local(const GraspsDocument& doc, const Index3& v, const std::string& metric, const std::string& dir) {
  std::printf("local analysis of voxel (%d, %d, %d), metric %s\n", v.i, v.j, v.k, metric.c_str());
  std::printf("  roll    score     rank  region occ/total  collisions  hits L/R  with normal\n");
  // A term the run did not compute is "-", never 0.
  auto term = [&](uint32_t bit, uint32_t value) { return doc.computed_terms & bit ? std::to_string(value) : "-"; };
  for (const GraspRecord& g : doc.grasps)
    std::printf("  %5.1f  %.6f  %4u  %6s/%-6s  %10s  %4s/%-4s %6s%s\n", g.roll_deg, g.score, g.rank,
                term(GM_TERM_REGION_OCCUPIED, g.terms.region_occupied).c_str(),
                term(GM_TERM_REGION_TOTAL, g.terms.region_total).c_str(),
                term(GM_TERM_COLLISIONS, g.terms.collisions).c_str(),
                term(GM_TERM_HITS_LEFT, g.terms.hits_left).c_str(),
                term(GM_TERM_HITS_RIGHT, g.terms.hits_right).c_str(),
                term(GM_TERM_HITS_WITH_NORMAL, g.terms.hits_with_normal).c_str(),
                std::isnan(g.standoff) ? "" : ("  standoff " + number_text(g.standoff) + " m").c_str());
  std::printf("  wrote %s/grasps.json\n", dir.c_str());
}

}  // namespace

int run_local(const RunOptions& o) {
  if (o.backend == "mpi")
    throw std::runtime_error("--backend mpi is for plan: local scores the rolls of one voxel; use --backend cpu");
  start_run(o);
  CommandObserver observer(o.quiet);
  std::optional<ProgressBar> bar;
  PlanHooks hooks = command_hooks(observer);
  hooks.progress = progress_to(bar);
  Planner planner(plan_request(o, true), std::move(hooks));
  prepare_at_point(planner);
  bar.emplace(!o.quiet && isatty(2));
  SweepResult r = planner.sweep(planner.prepared().candidates);
  print_sweep_notes(r, o.quiet);
  if (r.cancelled || interrupted()) {
    std::fprintf(stderr, "graspmap: interrupted; no output was written\n");
    return 3;
  }
  const PlanRequest request = planner.request();
  const PlanResult result = std::move(planner).finish(std::move(r));
  const PreparedPlan& job = *result.prepared;
  const Index3 v = job.target.surface.voxels[job.candidates.at(0)];
  const std::vector<GraspsDocument> docs = write_local_outputs(result, request, PlanOutputContext{o.command, {}}, o.out);
  for (size_t m = 0; m < job.metrics.size() && !o.quiet; ++m)
    print_local(docs[m], v, job.metrics[m].name, metric_folder(result, o.out, m));
  return 0;
}

}  // namespace graspmap::app
