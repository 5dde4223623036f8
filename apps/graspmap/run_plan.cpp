// `graspmap plan` and `graspmap local`: sweep, then one set of outputs per metric.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "graspmap/core/cancel.hpp"
#include "graspmap/io/grasps_json.hpp"
#include "graspmap/io/map_ply.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/resource_guard.hpp"
#include "graspmap/sweep.hpp"
#include "export.hpp"
#include "job.hpp"
#include "progress.hpp"
#include "ranks.hpp"

namespace graspmap::app {

using namespace graspmap::io;

namespace {

GraspsDocument base_document(const Job& job, const RunOptions& o, const SelectedMetric& m,
                             const SweepResult& r, double nms) {
  GraspsDocument d;
  d.version = GRASPMAP_VERSION;
  d.threads = r.threads;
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
  d.nms_radius = nms;
  d.top_k = o.top;
  d.candidates = r.candidates();
  d.s_load = job.target.seconds_load;
  d.s_prepare = job.target.seconds_prepare;
  d.s_score = r.seconds;
  return d;
}

GraspRecord record_of(const Job& job, const SweepResult& r, const std::vector<double>& scores,
                      uint64_t c, const Frame& f, uint32_t rank) {
  GraspRecord g;
  g.rank = rank;
  g.score = scores[c];
  g.voxel = job.target.surface.voxels[r.voxels[c / r.rolls]];
  g.frame = f;
  g.quaternion_wxyz = frame_quaternion(f);
  g.roll_index = uint32_t(c % r.rolls);
  g.roll_deg = roll_degrees(g.roll_index, r.rolls);
  g.terms = r.terms[c];
  return g;
}

MapPlyData map_data(const Job& job, const RunOptions& o, const SelectedMetric& m,
                    const SweepResult& r, const std::vector<double>& scores, double nms) {
  MapPlyData d;
  d.leaf = job.target.leaf;
  d.rolls = r.rolls;
  MapValues mv = reduce_map(scores, r.rolls);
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
  c.push_back({"resolution", exact(job.target.leaf)});
  for (const auto& kv : m.params()) c.push_back({kv.first, exact(kv.second)});
  c.push_back({"gripper", job.gripper.name});
  c.push_back({"gripper_width", exact(job.gripper.width)});
  c.push_back({"gripper_depth", exact(job.gripper.depth)});
  c.push_back({"gripper_thickness", exact(job.gripper.thickness)});
  c.push_back({"rolls", std::to_string(r.rolls)});
  c.push_back({"standoff", exact(o.standoff)});
  c.push_back({"nms_radius", exact(nms)});
  c.push_back({"normal_estimator", normal_estimator_name()});
  NormalParams np;
  np.radius = o.normal_radius;
  for (const auto& kv : normal_estimator_params(np)) c.push_back({"normal_" + kv.first, exact(kv.second)});
  c.push_back({"source", job.target.source});
  c.push_back({"colormap", "viridis"});
  return d;
}

std::vector<uint32_t> candidate_voxels(const Job& job, const RunOptions& o) {
  std::vector<uint32_t> v;
  const Surface& s = job.target.surface;
  for (uint32_t i = 0; i < s.voxels.size(); ++i) {
    if (!o.roi.empty()) {
      Vec3 c = voxel_centre(s.voxels[i], job.target.leaf);
      if (c.x < o.roi[0] || c.y < o.roi[1] || c.z < o.roi[2] || c.x > o.roi[3] || c.y > o.roi[4] ||
          c.z > o.roi[5])
        continue;
    }
    v.push_back(i);
  }
  return v;
}

// `exact_terms`: every candidate's terms are written (local), not only the
// best grasps' (which score above 0 and so are never settled by the floor).
SweepResult sweep(const Job& job, const RunOptions& o, const std::vector<uint32_t>& voxels,
                  const ProbeSetup& setup, bool exact_terms = false) {
  ProgressBar bar(!o.quiet && isatty(2));
  SweepOptions so;
  so.exact_terms = exact_terms;
  so.rolls = o.rolls;
  so.standoff = o.standoff;
  so.threads = o.threads;
  so.backend = o.backend == "reference" ? Backend::Reference : (o.backend == "cuda" ? Backend::Cuda : Backend::Cpu);
  so.cancel = &interrupted();
  so.progress = [&](uint64_t d, uint64_t t) { bar.update(d, t); };
  SweepResult r = run_sweep(job.target.grid, job.target.surface, setup, job.metrics, voxels, so);
  if (!o.quiet) {
    if (!r.device.empty()) std::fprintf(stderr, "graspmap: device %s\n", r.device.c_str());
    for (const std::string& n : r.notes) std::fprintf(stderr, "graspmap: note: %s\n", n.c_str());
  }
  return r;
}

}  // namespace

int run_plan(const RunOptions& o) {
  // --backend mpi (ranks.hpp): every rank prepares the target, then scores its
  // block of the candidate voxels; an error or interrupt on any rank ends all
  // of them after that phase, reported once by rank 0, which alone gathers
  // and writes. Without MPI the phases just run.
  RunOptions ro = o;
  if (!mpi_root()) ro.quiet = true;  // only rank 0 prints
  std::unique_ptr<Job> job;
  std::vector<uint32_t> voxels;
  ProbeSetup setup;
  SweepResult r;
  int status = on_all_ranks([&] {
    job = prepare_job(ro, true);
    voxels = candidate_voxels(*job, ro);
    if (voxels.empty())
      throw std::runtime_error(o.roi.empty() ? "the target has no surface voxel"
                                             : "no surface voxel lies inside --roi; widen it (see `graspmap info`)");
    if (mpi_root())  // rank 0 holds every candidate and writes every file
      guard_plan_resources(uint64_t(voxels.size()) * o.rolls, voxels.size(), o.rolls, o.top, job->metrics.size(), o.out);
    setup = make_probe_setup(job->gripper, job->target.leaf, metric_needs(job->metrics));
  });
  if (status < 0)
    status = on_all_ranks([&] {
      r = sweep(*job, ro, my_block(voxels), setup);
      if (r.cancelled || interrupted()) throw Interrupted();  // exit 3, no output written
    });
  if (status >= 0) return status;
  gather_blocks(r, voxels);
  if (!mpi_root()) return 0;
  const double h = job->target.leaf;
  const double nms = std::isnan(o.nms_radius) ? job->gripper.width / 2 : o.nms_radius;
  if (!o.quiet) {
    std::printf("target   %s (reader %s), leaf %s m, %llu occupied, %zu surface voxels\n",
                job->target.source.c_str(), job->target.reader.c_str(), fmt(h).c_str(),
                (unsigned long long)job->target.occupied, job->target.surface.voxels.size());
    std::printf("gripper  %s (W %s, D %s, T %s m), %u rolls%s\n", job->gripper.name.c_str(),
                fmt(job->gripper.width).c_str(), fmt(job->gripper.depth).c_str(),
                fmt(job->gripper.thickness).c_str(), o.rolls,
                job->gripper_model.empty() ? "" : ("; " + job->gripper_model).c_str());
    std::printf("scored   %llu candidates in %.3f s on %d threads: %.0f candidates/s (%.0f per thread)\n",
                (unsigned long long)r.candidates(), r.seconds, r.threads,
                r.seconds > 0 ? double(r.candidates()) / r.seconds : 0.0,
                r.seconds > 0 ? double(r.candidates()) / r.seconds / r.threads : 0.0);
    if (std::string ranks = ranks_summary(); !ranks.empty()) std::printf("%s\n", ranks.c_str());
  }
  std::vector<const LoadedPlugin*> exporters = select_exporters(job->plugins, o.formats);
  PendingOutputs pending;
  for (size_t m = 0; m < job->metrics.size(); ++m) {
    const SelectedMetric& met = job->metrics[m];
    const std::string dir = job->metrics.size() > 1 ? o.out + "/" + met.name : o.out;
    make_output_dirs(dir);
    std::vector<Grasp> best = best_grasps(r, r.scores[m], job->target.surface, h, o.standoff, o.top, nms);
    GraspsDocument doc = base_document(*job, o, met, r, nms);
    doc.computed_terms = computed_terms(setup);
    std::vector<uint32_t> grasp_map_index;
    for (size_t g = 0; g < best.size(); ++g) {
      doc.grasps.push_back(record_of(*job, r, r.scores[m], best[g].candidate, best[g].frame, uint32_t(g + 1)));
      grasp_map_index.push_back(uint32_t(best[g].candidate / r.rolls));
    }
    MapPlyData ply = map_data(*job, o, met, r, r.scores[m], nms);
    run_exporters(exporters, doc, ply, grasp_map_index, dir, pending);
    if (!o.quiet) {
      size_t positive = 0;
      for (double v : ply.value) positive += v > 0;
      std::printf("\nmetric   %s (%d): %zu of %zu mapped voxels score above 0; best grasps\n", met.name.c_str(),
                  met.id, positive, ply.value.size());
      std::printf("  rank  score     position (m)                        roll\n");
      for (const GraspRecord& g : doc.grasps)
        std::printf("  %4u  %.6f  (%9.4f, %9.4f, %9.4f)  %6.1f deg\n", g.rank, g.score, g.frame.o.x,
                    g.frame.o.y, g.frame.o.z, g.roll_deg);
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

int run_local(const RunOptions& o) {
  if (o.backend == "mpi")
    throw std::runtime_error("--backend mpi is for plan: local scores the rolls of one voxel; use --backend cpu");
  const std::string at_text = "--at " + fmt(o.at[0]) + " " + fmt(o.at[1]) + " " + fmt(o.at[2]);
  for (double x : o.at)
    if (!std::isfinite(x))
      throw std::runtime_error("local: " + at_text + " is not a finite point; give X Y Z in metres, on or near the target");
  auto job = prepare_job(o, true);
  const double h = job->target.leaf;
  const Surface& s = job->target.surface;
  // The point must lie in the grid: the target's occupied voxels grown by
  // the gripper's margin, where every candidate lies; beyond it the voxel
  // index would not even fit 32 bits (1e30), and a "nearest surface voxel"
  // of a point far away helps nobody.
  {
    const GridShape& g = job->target.grid.shape();
    const double lo[3] = {double(g.min.i) * h, double(g.min.j) * h, double(g.min.k) * h};
    const double hi[3] = {double(int64_t(g.min.i) + g.nx) * h, double(int64_t(g.min.j) + g.ny) * h,
                          double(int64_t(g.min.k) + g.nz) * h};
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && o.at[size_t(a)] >= lo[a] && o.at[size_t(a)] < hi[a];
    if (!inside)
      throw std::runtime_error("local: " + at_text + " lies outside the target's grid [" + fmt(lo[0]) + ", " +
                               fmt(hi[0]) + "] x [" + fmt(lo[1]) + ", " + fmt(hi[1]) + "] x [" + fmt(lo[2]) + ", " +
                               fmt(hi[2]) + "] m (its occupied voxels grown by the gripper's margin); give a point on or near "
                               "the target (see `graspmap info`)");
  }
  Index3 v{int32_t(cell_of(o.at[0], h)), int32_t(cell_of(o.at[1], h)), int32_t(cell_of(o.at[2], h))};
  int64_t idx = s.find(job->target.grid, v.i, v.j, v.k);
  if (idx < 0) {
    double best = INFINITY;
    Index3 near{};
    for (const Index3& q : s.voxels) {
      double d = norm(voxel_centre(q, h) - Vec3{o.at[0], o.at[1], o.at[2]});
      if (d < best) best = d, near = q;
    }
    Vec3 c = voxel_centre(near, h);
    throw std::runtime_error("the point (" + fmt(o.at[0]) + ", " + fmt(o.at[1]) + ", " + fmt(o.at[2]) +
                             ") is not in a surface voxel; the nearest surface voxel's centre is (" +
                             exact(c.x) + ", " + exact(c.y) + ", " + exact(c.z) + ")");
  }
  ProbeSetup setup = make_probe_setup(job->gripper, h, metric_needs(job->metrics));
  SweepResult r = sweep(*job, o, {uint32_t(idx)}, setup, true);
  if (r.cancelled || interrupted()) {
    std::fprintf(stderr, "graspmap: interrupted; no output was written\n");
    return 3;
  }
  const double nms = std::isnan(o.nms_radius) ? job->gripper.width / 2 : o.nms_radius;
  for (size_t m = 0; m < job->metrics.size(); ++m) {
    const SelectedMetric& met = job->metrics[m];
    const std::string dir = job->metrics.size() > 1 ? o.out + "/" + met.name : o.out;
    make_output_dirs(dir);
    GraspsDocument doc = base_document(*job, o, met, r, nms);
    doc.computed_terms = computed_terms(setup);
    doc.local = true;
    doc.at = {o.at[0], o.at[1], o.at[2]};
    // Rank of each roll by score (ties: lower roll first), entries in roll order.
    std::vector<uint32_t> order(r.rolls);
    for (uint32_t k = 0; k < r.rolls; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      return r.scores[m][a] > r.scores[m][b] || (r.scores[m][a] == r.scores[m][b] && a < b);
    });
    std::vector<uint32_t> rank(r.rolls);
    for (uint32_t p = 0; p < r.rolls; ++p) rank[order[p]] = p + 1;
    const Vec3 c = voxel_centre(v, h);
    for (uint32_t k = 0; k < r.rolls; ++k) {
      Frame f = candidate_frame(c, s.normals[size_t(idx)], o.standoff, k, r.rolls);
      doc.grasps.push_back(record_of(*job, r, r.scores[m], k, f, rank[k]));
    }
    write_grasps_json(dir + "/grasps.json", doc);
    if (!o.quiet) {
      std::printf("local analysis of voxel (%d, %d, %d), metric %s\n", v.i, v.j, v.k, met.name.c_str());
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
  }
  return 0;
}

}  // namespace graspmap::app
