// --backend cuda, the host side: upload once, score in batches sized to the
// device's free memory, gather terms and scores into the same arrays the CPU
// sweep fills, and score CPU-only metrics on the host from the device's
// probes. Device-independent (sweep_device.hpp), so the emulated device runs
// all of it in CI.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "backends/backend.hpp"
#include "backends/cuda/cuda_backend.hpp"
#include "backends/cuda/sweep_device.hpp"
#include "graspmap/core/cancel.hpp"
#include "graspmap/core/parallel_error.hpp"
#include "graspmap/normals.hpp"

namespace graspmap {

namespace {

// The grid, surface, gripper and metric formulas uploaded to the device,
// candidates scored there in batches; a metric without a device formula
// (gm_metric.gpu_formula) is scored on the host from the device's
// probes, and a note says so. Same terms as the cpu backend, scores within
// spec section 7's 1e-12.
void sweep_on_device(const SweepInput& in, SweepResult& r) {
  const Grid& g = in.grid;
  const Surface& s = in.surface;
  const ProbeSetup& setup = in.setup;
  const std::vector<SelectedMetric>& metrics = in.metrics;
  const std::vector<uint32_t>& voxels = in.voxels;
  const SweepOptions& opt = in.opt;
  const uint64_t n = voxels.size();
  const uint32_t R = opt.rolls;
  // The device copies back rays but neither frames nor the surface's
  // normals: a metric reading contacts has no path here.
  for (const SelectedMetric& m : metrics)
    if (m.api->needs & GM_NEEDS_CONTACTS)
      throw std::runtime_error("--backend cuda: metric '" + m.name +
                               "' reads contact geometry (GM_NEEDS_CONTACTS), which the cuda backend does not "
                               "provide; use --backend cpu or reference for it");

  std::unique_ptr<SweepDevice> dev = open_sweep_device();
  r.device = dev->describe();

  // Which metrics the device evaluates; the rest are scored here.
  std::vector<size_t> on_device, on_host;
  for (size_t m = 0; m < metrics.size(); ++m) (metrics[m].gpu_formula ? on_device : on_host).push_back(m);
  for (size_t m : on_host)
    r.notes.push_back("metric '" + metrics[m].name +
                      "' has no GPU implementation (gpu_formula 0): the GPU computes its probes, the CPU scores them");

  SweepUpload u = grid_upload(g);
  BrickIndex bricks;
  if (setup.needs & GM_NEEDS_BODY) {
    bricks = g.visit([](const auto& x) { return BrickIndex(x); });
    u.bricks = bricks.view();
    u.nsat = bricks.prefix_counts().size();
  }
  u.surface_voxels = s.voxels.data();
  u.keys = s.keys.data();
  u.normals = s.normals.data();
  u.nsurface = s.voxels.size();
  u.voxels = voxels.data();
  u.nvoxels = n;
  u.rolls = R;
  u.standoff = opt.standoff;
  u.leaf = g.leaf();
  u.roll_cos.resize(R);
  u.roll_sin.resize(R);
  for (uint32_t k = 0; k < R; ++k) roll_cos_sin(k, R, u.roll_cos[k], u.roll_sin[k]);
  u.boxes = setup.boxes;
  u.rays = setup.ray_set();
  u.nrays = setup.rays();
  if (!u.nrays) u.rays.pairs = 0;
  const uint32_t nscratch = std::max<uint32_t>(u.nrays, 2);
  u.ctx = setup.context();
  for (size_t m : on_device) {
    u.formula.push_back(metrics[m].gpu_formula);
    u.param_offset.push_back(uint32_t(u.params.size()));
    u.params.insert(u.params.end(), metrics[m].values.begin(), metrics[m].values.end());
  }
  dev->upload(u);
  r.seconds_setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - in.start).count();

  // Batches of whole voxels, each candidate costing its terms, rays, scratch
  // and scores on the device (and the same again on the host): a quarter of
  // the free memory, at most 2^22 candidates.
  const uint64_t per = sizeof(ProbeTerms) + uint64_t(u.nrays) * sizeof(gm_ray) + uint64_t(nscratch) * 8 +
                       8 * uint64_t(on_device.size());
  const uint64_t fit = std::max<uint64_t>(dev->free_bytes() / 4 / per, R);
  const uint64_t batch_voxels = opt.device_batch_voxels
                                    ? opt.device_batch_voxels
                                    : std::max<uint64_t>(1, std::min<uint64_t>(fit, uint64_t(1) << 22) / R);
  const bool rays_back = !on_host.empty() && u.nrays > 0;
  std::vector<double> scores;
  std::vector<gm_ray> rays;
  for (uint64_t v0 = 0; v0 < n; v0 += batch_voxels) {
    if (opt.cancel && opt.cancel->load()) break;
    const uint64_t nv = std::min(batch_voxels, n - v0), first = v0 * R, count = nv * R;
    scores.resize(count * on_device.size());
    rays.resize(rays_back ? count * u.nrays : 0);
    dev->run(first, count, r.terms.data() + first, scores.data(), rays_back ? rays.data() : nullptr);
    for (size_t d = 0; d < on_device.size(); ++d) {
      std::copy(scores.begin() + d * count, scores.begin() + (d + 1) * count, r.scores[on_device[d]].begin() + first);
      // The device's formulas meet the same check as a plugin's scores
      // (and their -0.0 becomes +0.0, as on the CPU).
      for (uint64_t v = 0; v < nv; ++v) {
        std::string e = checked_scores(metrics[on_device[d]], r.scores[on_device[d]].data() + first + v * R, R,
                                       s.voxels[voxels[v0 + v]]);
        if (!e.empty()) throw std::runtime_error(e);
      }
    }
    if (!on_host.empty()) {
      ParallelError error;  // parallel_error.hpp: nothing may leave the region
#pragma omp parallel num_threads(r.threads)
      {
        std::vector<gm_probes> probes;
        std::vector<double> scratch;
        error.run(-1, [&] {
          probes.resize(R);
          scratch.resize(nscratch);
        });
#pragma omp for schedule(dynamic, 16)
        for (int64_t v = 0; v < int64_t(nv); ++v) {
          if (error.skips(v)) continue;
          error.run(v, [&] {
            for (uint32_t k = 0; k < R; ++k) {
              const uint64_t t = uint64_t(v) * R + k;
              probes[k] = probes_of(r.terms[first + t], rays_back ? rays.data() + t * u.nrays : nullptr);
            }
            for (size_t m : on_host) {
              const uint32_t nt = metrics[m].api->term_count;
              std::string e = score_voxel(metrics[m], u.ctx, probes.data(), R,
                                          r.scores[m].data() + first + uint64_t(v) * R, scratch.data(),
                                          s.voxels[voxels[v0 + uint64_t(v)]], nullptr,
                                          nt ? r.metric_terms[m].data() + (first + uint64_t(v) * R) * nt : nullptr);
              if (!e.empty()) throw std::runtime_error(e);
            }
          });
        }
      }
      error.rethrow();
    }
    if (opt.progress) opt.progress(first + count, n * R);
  }
  r.cancelled = opt.cancel && opt.cancel->load();
}

class CudaBackend final : public SweepBackend {
 public:
  const char* name() const override { return "cuda"; }
  bool built() const override { return cuda_built(); }
  void sweep(const SweepInput& in, SweepResult& r) const override { sweep_on_device(in, r); }
};

}  // namespace

const SweepBackend& cuda_backend() {
  static const CudaBackend b;
  return b;
}

Surface prepare_surface_cuda(const Grid& g, const NormalParams& p) {
  std::unique_ptr<SweepDevice> dev = open_sweep_device();
  SweepUpload u = grid_upload(g);
  dev->upload(u);
  Surface s = surface_from_mask(u, dev->surface_mask());
  // The normals, with the surface voxels uploaded, in batches whose scratch
  // takes at most a quarter of the free device memory.
  u.surface_voxels = s.voxels.data();
  u.keys = s.keys.data();
  u.nsurface = s.voxels.size();
  s.normals.assign(s.voxels.size(), undefined_normal());
  u.normals = s.normals.data();
  dev->upload(u);
  const NormalTableData tables(normal_radius(p));
  const uint64_t per = normal_scratch_bytes(tables.view) + sizeof(Vec3);
  const uint64_t batch = std::max<uint64_t>(1, std::min<uint64_t>(dev->free_bytes() / 4 / per, uint64_t(1) << 20));
  for (uint64_t first = 0; first < u.nsurface; first += batch) {
    throw_if_cancelled(p.cancel);
    dev->normals(tables.view, first, std::min(batch, u.nsurface - first), s.normals.data() + first);
  }
  throw_if_cancelled(p.cancel);
  return s;
}

}  // namespace graspmap
