#include "graspmap/sweep.hpp"

#include <omp.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <new>
#include <stdexcept>
#include <string>

#include "graspmap/octree_oracle.hpp"
#include "graspmap/core/parallel_error.hpp"
#include "graspmap/pose.hpp"

namespace graspmap {

const char* backend_name(Backend b) {
  return b == Backend::Cpu ? "cpu" : (b == Backend::Reference ? "reference" : "cuda");
}

namespace {
// CPU time of the calling thread, in nanoseconds.
int64_t thread_cpu_ns() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

// Capacity for n elements of a fresh vector, its pages first touched by
// `threads` threads: on a virtual machine a page fault costs about 10 us
// (here), and a map's arrays take thousands of them, which one thread
// would take in turn. Huge pages are asked for first (fewer faults where
// the kernel grants them).
template <class T, class A>
void reserve_touched(std::vector<T, A>& v, size_t n, int threads) {
  v.reserve(n);
  huge_pages::advise(v.data(), n * sizeof(T));
  char* p = reinterpret_cast<char*>(v.data());
  const int64_t pages = int64_t((n * sizeof(T) + 4095) / 4096);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int64_t q = 0; q < pages; ++q) p[q * 4096] = 0;
}
}  // namespace

int resolve_threads(int threads) { return threads > 0 ? threads : omp_get_num_procs(); }

SweepResult sized_sweep_result(const std::vector<uint32_t>& voxels, size_t metrics, const SweepOptions& opt) {
  SweepResult r;
  r.voxels = voxels;
  r.rolls = opt.rolls;
  r.threads = resolve_threads(opt.threads);
  const uint64_t c = uint64_t(voxels.size()) * opt.rolls;
  reserve_touched(r.terms, c, r.threads);
  r.terms.assign(c, ProbeTerms{});
  r.scores.resize(metrics);
  for (auto& v : r.scores) {
    reserve_touched(v, c, r.threads);
    v.assign(c, 0.0);
  }
  return r;
}

std::string checked_scores(const SelectedMetric& m, double* scores, uint32_t R, const Index3& voxel) {
  for (uint32_t k = 0; k < R; ++k) {
    // NaN fails both comparisons: no NaN, and nothing outside [0, 1], may
    // reach the map's max or the best grasps' sort (whose order a NaN
    // leaves undefined).
    if (!(scores[k] >= 0.0 && scores[k] <= 1.0)) {
      char v[32];
      std::snprintf(v, sizeof v, "%.17g", scores[k]);
      return "metric '" + m.name + "' returned " + v + " for candidate voxel (" + std::to_string(voxel.i) + ", " +
             std::to_string(voxel.j) + ", " + std::to_string(voxel.k) + ") roll " + std::to_string(k) + " of " +
             std::to_string(R) + "; scores must lie in [0, 1]: fix or remove the plugin " +
             (m.plugin ? m.plugin->path : m.name);
    }
    // -0.0 (M4: a negative ray sum times a collision factor of 0) as +0.0,
    // so that no output writes "-0"; every other value is unchanged.
    scores[k] += 0.0;
  }
  return {};
}

std::string score_voxel(const SelectedMetric& m, const gm_metric_context& ctx, const gm_probes* probes, uint32_t R,
                        double* scores, double* scratch, const Index3& voxel) {
  char err[512];
  err[0] = 0;
  const gm_score_args args{sizeof(gm_score_args), m.values.data(), &ctx, probes, R, scores, scratch, err, sizeof err};
  if (m.plugin->score(args) == GM_OK)
    return checked_scores(m, scores, R, voxel);
  return "metric '" + m.name + "' failed: " + (err[0] ? err : "no message");
}

template <class G>
SweepResult run_sweep(const G& g, const Surface& s, const ProbeSetup& setup,
                      const std::vector<SelectedMetric>& metrics, const std::vector<uint32_t>& voxels,
                      const SweepOptions& opt) {
  auto t0 = std::chrono::steady_clock::now();
  SweepResult r = sized_sweep_result(voxels, metrics.size(), opt);
  const uint64_t n = voxels.size();
  const uint32_t R = opt.rolls;
  const uint32_t nrays = setup.rays();
  const gm_metric_context ctx = setup.context();
  const double h = g.leaf();
  std::atomic<uint64_t> done{0};
  ParallelError error;  // template jobs are items [0, jobs), voxel v is item jobs + v
  auto last_report = std::chrono::steady_clock::now();
  std::unique_ptr<octomap::OcTree> tree;
  BrickIndex bricks;
  if (opt.backend == Backend::Reference)
    tree = octree_of(g);
  else if (setup.needs & GM_NEEDS_BODY)
    bricks = BrickIndex(g);  // lets body boxes in free space be skipped
  const OctreeOracle oracle{tree.get()};
  const ScoreFloor floor = (tree || opt.exact_terms) ? ScoreFloor() : ScoreFloor(metrics);
  if (floor.active()) r.settled.assign(r.terms.size(), 0);
  const BrickIndex* bi = bricks.empty() ? nullptr : &bricks;
  // Span templates for the normals many voxels share: planned here (timed
  // as CPU time of the scoring), built by the threads before the sweep.
  const int64_t plan0 = thread_cpu_ns();
  SpanTemplates templates =
      !tree && opt.span_templates
          ? SpanTemplates(s, voxels, setup.boxes, g.shape(), R, opt.standoff, kTemplateMinVoxels, kTemplateMaxRows)
          : SpanTemplates();
  std::atomic<int64_t> cpu_ns{thread_cpu_ns() - plan0};
  std::atomic<uint64_t> templated{0};
  // The rolls' cosines and sines, once (candidate_frame's own values):
  // every candidate's frame is then candidate_frame_cs, without a libm call.
  std::vector<double> roll_cos(R), roll_sin(R);
  for (uint32_t k = 0; k < R; ++k) roll_cos_sin(k, R, roll_cos[k], roll_sin[k]);
  r.seconds_setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const int64_t jobs = int64_t(templates.jobs());
#pragma omp parallel num_threads(r.threads)
  {
    // Per-thread buffers, sized once: no allocation per candidate. A thread
    // that cannot have them fails the whole region (item -1) but still meets
    // both loops.
    std::vector<gm_ray> rays;
    std::vector<gm_probes> probes;
    std::vector<double> scratch;
    error.run(-1, [&] {
      rays.resize(size_t(R) * std::max<uint32_t>(nrays, 1));
      probes.resize(R);
      scratch.resize(size_t(std::max<uint32_t>(nrays, 2)));
    });
    const int64_t c0 = thread_cpu_ns();
    uint64_t my_templated = 0;
#pragma omp for schedule(dynamic, 1)
    for (int64_t j = 0; j < jobs; ++j) {
      if (error.skips(j)) continue;
      error.run(j, [&] {
        if (j == 0 && test_fault("span-template-build")) throw std::bad_alloc();
        templates.build(size_t(j), setup.boxes);
      });
    }
#pragma omp for schedule(dynamic, 16) nowait
    for (int64_t v = 0; v < int64_t(n); ++v) {
      if (error.skips(jobs + v) || (opt.cancel && opt.cancel->load(std::memory_order_relaxed))) continue;
      error.run(jobs + v, [&] {
        const uint32_t si = voxels[size_t(v)];
        const Vec3 c = voxel_centre(s.voxels[si], h);
        const Frame f0 = candidate_frame_cs(c, s.normals[si], opt.standoff, roll_cos[0], roll_sin[0]);
        // Body boxes free at every roll of this voxel, proven once for all R
        // (not with a score floor: it settles most candidates before their
        // base, and the proof would cost more than it saves; nor when every
        // roll has a span template, which does not use it).
        bool solved_roll = false;
        for (uint32_t k = 0; k < R && !solved_roll; ++k) solved_roll = !templates.at(size_t(v), k);
        const uint64_t free_body =
            (!tree && R > 1 && !floor.active() && solved_roll) ? roll_free_body(g, setup, f0, bi) : 0;
        // The floor pays only where candidates settle (a candidate it does not
        // settle costs more than one pass over every term): roll 0 tries it,
        // and each later roll while the rolls before it settled; after the
        // first that does not, the voxel's other rolls count every term in one
        // pass (neighbouring rolls mostly agree). The choice depends on the
        // voxel alone, so no thread or rank count changes it.
        bool try_floor = floor.active();
        for (uint32_t k = 0; k < R; ++k) {
          const Frame f = k == 0 ? f0 : candidate_frame_cs(c, s.normals[si], opt.standoff, roll_cos[k], roll_sin[k]);
          if (tree) {
            probe_reference(g, s, setup, f, oracle, probes[k], rays.data() + size_t(k) * nrays);
          } else {
            const TemplateRef tp = templates.at(size_t(v), k);
            my_templated += bool(tp);
            // A template's floored count never costs more than its full one
            // (its parts are counted in order either way): it always tries.
            const bool use_floor = floor.active() && (try_floor || bool(tp));
            const bool settled = probe_fast(g, s, setup, f, probes[k], rays.data() + size_t(k) * nrays, bi, nullptr,
                                            free_body, use_floor ? &floor : nullptr, tp, s.voxels[si]);
            if (settled) r.settled[size_t(v) * R + k] = 1;
            try_floor = try_floor && settled;
          }
          r.terms[size_t(v) * R + k] = terms_of(probes[k]);
        }
        for (size_t m = 0; m < metrics.size(); ++m) {
          std::string e = score_voxel(metrics[m], ctx, probes.data(), R, r.scores[m].data() + size_t(v) * R,
                                      scratch.data(), s.voxels[si]);
          if (!e.empty()) throw std::runtime_error(e);
        }
        uint64_t d = done.fetch_add(R, std::memory_order_relaxed) + R;
        if (opt.progress && omp_get_thread_num() == 0) {
          auto now = std::chrono::steady_clock::now();
          if (now - last_report > std::chrono::milliseconds(200)) {
            last_report = now;
            opt.progress(d, n * R);
          }
        }
      });
    }
    templated.fetch_add(my_templated);
    cpu_ns.fetch_add(thread_cpu_ns() - c0);
  }
  r.cpu_seconds = double(cpu_ns.load()) * 1e-9;
  r.templated = templated.load();
  r.templates = templates.built();
  error.rethrow();
  r.cancelled = opt.cancel && opt.cancel->load();
  if (opt.progress && !r.cancelled) opt.progress(n * R, n * R);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

template SweepResult run_sweep<OccupancyGrid>(const OccupancyGrid&, const Surface&, const ProbeSetup&,
                                             const std::vector<SelectedMetric>&, const std::vector<uint32_t>&,
                                             const SweepOptions&);
template SweepResult run_sweep<SparseGrid>(const SparseGrid&, const Surface&, const ProbeSetup&,
                                          const std::vector<SelectedMetric>&, const std::vector<uint32_t>&,
                                          const SweepOptions&);

SweepResult run_sweep(const Grid& g, const Surface& s, const ProbeSetup& setup,
                      const std::vector<SelectedMetric>& metrics, const std::vector<uint32_t>& voxels,
                      const SweepOptions& opt) {
  if (opt.backend == Backend::Cuda) return run_sweep_cuda(g, s, setup, metrics, voxels, opt);
  return g.visit([&](const auto& x) { return run_sweep(x, s, setup, metrics, voxels, opt); });
}

MapValues reduce_map(const std::vector<double>& scores, uint32_t R) {
  MapValues m;
  const size_t n = R ? scores.size() / R : 0;
  m.value.resize(n);
  m.best_roll.resize(n);
  for (size_t v = 0; v < n; ++v) {
    uint32_t best = 0;
    for (uint32_t k = 1; k < R; ++k)
      if (scores[v * R + k] > scores[v * R + best]) best = k;
    m.value[v] = scores[v * R + best];
    m.best_roll[v] = uint8_t(best);
  }
  return m;
}

std::vector<Grasp> best_grasps(const SweepResult& r, const std::vector<double>& scores,
                               const Surface& s, double h, double standoff, uint32_t top_k,
                               double nms_radius) {
  std::vector<uint64_t> order;
  for (uint64_t c = 0; c < scores.size(); ++c)
    if (scores[c] > 0) order.push_back(c);
  // Candidate index order is voxel order, then roll: the spec's tie-breaks.
  // A total order (score, then index) with std::sort: the same result as a
  // stable sort, without its temporary buffer (which GCC 12's libstdc++
  // frees in a way ASan reports as an alloc-dealloc mismatch).
  std::sort(order.begin(), order.end(),
            [&](uint64_t a, uint64_t b) { return scores[a] > scores[b] || (scores[a] == scores[b] && a < b); });
  const double radius = nms_radius + 1e-6 * h;
  std::vector<Grasp> kept;
  for (uint64_t c : order) {
    if (kept.size() >= top_k) break;
    Grasp gsp;
    gsp.candidate = c;
    gsp.surface_index = r.voxels[c / r.rolls];
    gsp.roll = uint32_t(c % r.rolls);
    gsp.score = scores[c];
    gsp.frame = candidate_frame(voxel_centre(s.voxels[gsp.surface_index], h),
                                s.normals[gsp.surface_index], standoff, gsp.roll, r.rolls);
    bool near = false;
    for (const Grasp& k : kept)
      if (norm(gsp.frame.o - k.frame.o) <= radius) {
        near = true;
        break;
      }
    if (!near) kept.push_back(gsp);
  }
  return kept;
}

}  // namespace graspmap
