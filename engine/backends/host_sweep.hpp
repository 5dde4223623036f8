// The parallel loop of the backends that score on the host's cores (cpu,
// reference): OpenMP over the swept voxels (dynamic schedule), each thread
// with its ray, probe and scratch buffers sized once, a voxel's R candidates
// probed by the backend, then their terms stored and every metric's scores
// checked, by index into r's pre-sized arrays (no thread count changes a
// bit). No exception leaves the region: the jobs and the voxels run through
// one ParallelError (the lowest failing index is reported).
#pragma once

#include <omp.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "backends/backend.hpp"
#include "graspmap/core/parallel_error.hpp"
#include "graspmap/pose.hpp"

namespace graspmap {

// CPU time of the calling thread, in nanoseconds.
inline int64_t thread_cpu_ns() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

// The rolls' cosines and sines, once (candidate_frame's own values): every
// candidate's frame is then candidate_frame_cs, without a libm call.
struct RollTable {
  std::vector<double> cos, sin;
  explicit RollTable(uint32_t rolls) : cos(rolls), sin(rolls) {
    for (uint32_t k = 0; k < rolls; ++k) roll_cos_sin(k, rolls, cos[k], sin[k]);
  }
};

// The frames of swept voxel v's R candidates, as gm_frame (what a metric of
// GM_NEEDS_CONTACTS reads).
inline void candidate_frames(const SweepInput& in, int64_t v, const RollTable& roll, gm_frame* out) {
  const uint32_t si = in.voxels[size_t(v)];
  const Vec3 c = voxel_centre(in.surface.voxels[si], in.grid.leaf());
  auto put = [](double* o, const Vec3& a) { o[0] = a.x, o[1] = a.y, o[2] = a.z; };
  for (uint32_t k = 0; k < in.opt.rolls; ++k) {
    const Frame f = candidate_frame_cs(c, in.surface.normals[si], in.opt.standoff, roll.cos[k], roll.sin[k]);
    put(out[k].origin, f.o);
    put(out[k].x, f.x);
    put(out[k].y, f.y);
    put(out[k].z, f.z);
  }
}

// Runs job(j) for j in [0, jobs) (work every voxel may need, such as span
// templates), then probe_voxel(v, probes, rays) for each swept voxel v: it
// fills probes[0, R) and rays (R * setup.rays() entries) and returns how
// many of its candidates it counted through a template. Sets r.cpu_seconds
// (the threads' CPU time, plus `cpu_ns_before` spent before the loop),
// r.templated and r.cancelled; rethrows the first failure.
template <class Job, class ProbeVoxel>
void sweep_on_host(const SweepInput& in, SweepResult& r, int64_t cpu_ns_before, int64_t jobs, Job&& job,
                   ProbeVoxel&& probe_voxel) {
  const SweepOptions& opt = in.opt;
  const uint64_t n = in.voxels.size();
  const uint32_t R = opt.rolls;
  const uint32_t nrays = in.setup.rays();
  const gm_metric_context ctx = in.setup.context();
  const bool want_contacts = (in.setup.needs & GM_NEEDS_CONTACTS) != 0;
  const gm_contact_geometry shared_contacts = contact_geometry(in.surface, opt);
  const RollTable roll(want_contacts ? R : 0);
  std::atomic<uint64_t> done{0};
  constexpr uint64_t kProgressBatch = 4096;  // candidates a thread scores between two additions to `done`
  ParallelError error;  // jobs are items [0, jobs), voxel v is item jobs + v
  auto last_report = std::chrono::steady_clock::now();
  std::atomic<int64_t> cpu_ns{cpu_ns_before};
  std::atomic<uint64_t> templated{0};
#pragma omp parallel num_threads(r.threads)
  {
    // Per-thread buffers, sized once: no allocation per candidate. A thread
    // that cannot have them fails the whole region (item -1) but still meets
    // both loops.
    std::vector<gm_ray> rays;
    std::vector<gm_probes> probes;
    std::vector<double> scratch;
    std::vector<gm_frame> frames;  // the voxel's R candidates', for GM_NEEDS_CONTACTS
    gm_contact_geometry contacts = shared_contacts;
    error.run(-1, [&] {
      rays.resize(size_t(R) * std::max<uint32_t>(nrays, 1));
      probes.resize(R);
      scratch.resize(size_t(std::max<uint32_t>(nrays, 2)));
      frames.resize(want_contacts ? R : 0);
    });
    contacts.frames = frames.data();
    // The progress count is shared by the threads: each adds its candidates
    // in batches, so that its cache line is not handed between the cores at
    // every voxel, and only the reporting thread reads the clock.
    uint64_t unreported = 0;
    const bool reporter = opt.progress && omp_get_thread_num() == 0;
    auto report = [&] {
      const uint64_t d = done.fetch_add(unreported, std::memory_order_relaxed) + unreported;
      unreported = 0;
      if (!reporter) return;
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report > std::chrono::milliseconds(200)) {
        last_report = now;
        opt.progress(d, n * R);
      }
    };
    const int64_t c0 = thread_cpu_ns();
    uint64_t my_templated = 0;
#pragma omp for schedule(dynamic, 1)
    for (int64_t j = 0; j < jobs; ++j) {
      // Cancelled: the voxel loop below skips every voxel, so no job is needed.
      if (error.skips(j) || (opt.cancel && opt.cancel->load(std::memory_order_relaxed))) continue;
      error.run(j, [&] { job(j); });
    }
#pragma omp for schedule(dynamic, 16) nowait
    for (int64_t v = 0; v < int64_t(n); ++v) {
      if (error.skips(jobs + v) || (opt.cancel && opt.cancel->load(std::memory_order_relaxed))) continue;
      error.run(jobs + v, [&] {
        const Index3 at = in.surface.voxels[in.voxels[size_t(v)]];
        my_templated += probe_voxel(v, probes.data(), rays.data());
        for (uint32_t k = 0; k < R; ++k) r.terms[size_t(v) * R + k] = terms_of(probes[k]);
        if (want_contacts) candidate_frames(in, v, roll, frames.data());
        for (size_t m = 0; m < in.metrics.size(); ++m) {
          const SelectedMetric& sm = in.metrics[m];
          const uint32_t nt = sm.api->term_count;
          std::string e = score_voxel(sm, ctx, probes.data(), R, r.scores[m].data() + size_t(v) * R, scratch.data(),
                                      at, (sm.api->needs & GM_NEEDS_CONTACTS) ? &contacts : nullptr,
                                      nt ? r.metric_terms[m].data() + size_t(v) * R * nt : nullptr);
          if (!e.empty()) throw std::runtime_error(e);
        }
        unreported += R;
        if (unreported >= kProgressBatch) report();
      });
    }
    templated.fetch_add(my_templated);
    cpu_ns.fetch_add(thread_cpu_ns() - c0);
  }
  r.cpu_seconds = double(cpu_ns.load()) * 1e-9;
  r.templated = templated.load();
  error.rethrow();
  r.cancelled = opt.cancel && opt.cancel->load();
  if (opt.progress && !r.cancelled) opt.progress(n * R, n * R);
}

// A host backend: its name, and Sweep{}(grid, in, r) for the grid's layout
// (OccupancyGrid or SparseGrid).
template <class Sweep>
class HostBackend final : public SweepBackend {
 public:
  explicit HostBackend(const char* name) : name_(name) {}
  const char* name() const override { return name_; }
  void sweep(const SweepInput& in, SweepResult& r) const override {
    in.grid.visit([&](const auto& g) { Sweep{}(g, in, r); });
  }

 private:
  const char* name_;
};

}  // namespace graspmap
