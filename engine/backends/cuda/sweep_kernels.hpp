// The bodies of the CUDA backend's kernels, as plain functions of one index
// over plain views (hd.hpp): the device runs them one thread per index, and
// the host's emulated device (emulated_device.cpp) runs the very same functions
// in a loop, so CI tests every line the GPU executes except the launch.
//
// candidate_body: one candidate (surface voxel v, roll k) posed, probed and
// scored by every metric with a device formula (scoring.h). surface_body: one
// 64-bit word of the surface mask (surface.hpp's rule).
#pragma once

#include <cstdint>

#include "graspmap/core/hd.hpp"
#include "graspmap/normal_core.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/probe_core.hpp"
#include "graspmap/scoring.h"
#include "graspmap/surface.hpp"

namespace graspmap {

// One launch's candidates [first, first + count) and where their outputs
// go, indexed by c - first.
struct CandidateBatch {
  uint64_t first = 0, count = 0;
  ProbeTerms* terms = nullptr;
  gm_ray* ray_out = nullptr;  // count * nrays
  double* scratch = nullptr;  // count * nscratch
  double* scores = nullptr;   // nmetrics * count, metric-major
};

// Where candidate (swept voxel v, roll k) stands: its surface voxel, and the
// frame's roll.
struct CandidatePoses {
  const uint32_t* voxels = nullptr;  // surface indices of the swept voxels
  const Index3* surface_voxels = nullptr;
  const double* roll_cos = nullptr;  // host std::cos / std::sin of k*pi/R
  const double* roll_sin = nullptr;
  uint32_t rolls = 1;
  double standoff = 0, leaf = 0;
};

// The metrics with a device formula (scoring.h) and their parameters.
struct DeviceMetrics {
  gm_metric_context ctx{};
  uint32_t count = 0;
  const uint32_t* formula = nullptr;
  const double* params = nullptr;
  const uint32_t* param_offset = nullptr;  // metric m's parameters start at params + param_offset[m]
};

// Everything candidate_body reads and writes: pointers into one memory
// (device memory for the GPU, host memory for the emulation).
template <class View>
struct CandidateArgs {
  View grid;
  BrickView bricks;        // bricks.sat == nullptr: no skipping (terms are identical)
  SurfaceView surface;
  const BoxSet* boxes = nullptr;
  RaySet rays;             // ray_y / ray_z point into the same memory
  uint32_t nrays = 0;      // rays per candidate (0: no rays walked)
  uint32_t nscratch = 2;   // scratch doubles per candidate: max(nrays, 2)
  CandidatePoses poses;
  DeviceMetrics metrics;
  CandidateBatch batch;
};

template <class View>
GM_HD inline void candidate_body(const CandidateArgs<View>& a, uint64_t t) {
  const CandidateBatch& b = a.batch;
  const uint64_t c = b.first + t;
  const CandidatePoses& q = a.poses;
  const uint64_t v = c / q.rolls;
  const uint32_t k = uint32_t(c % q.rolls);
  const uint32_t si = q.voxels[v];
  const Vec3 centre = voxel_centre(q.surface_voxels[si], q.leaf);
  const Frame f = candidate_frame_cs(centre, a.surface.normals[si], q.standoff, q.roll_cos[k], q.roll_sin[k]);
  gm_probes p = gm_probes{};
  probe_boxes_core(a.grid, *a.boxes, f, p, a.bricks.sat ? &a.bricks : nullptr, nullptr);
  if (a.nrays) {
    GridAccessor<View> acc(a.grid);
    probe_rays_core(a.surface, a.grid.shape(), a.rays, f,
                    [&](int32_t i, int32_t j, int32_t kk) { return acc.occupied(i, j, kk); }, p,
                    b.ray_out + t * a.nrays);
  }
  b.terms[t] = terms_of(p);
  double* scratch = b.scratch + t * a.nscratch;
  const DeviceMetrics& dm = a.metrics;
  for (uint32_t m = 0; m < dm.count; ++m)
    b.scores[uint64_t(m) * b.count + t] =
        gm_thesis_score(dm.formula[m], dm.params + dm.param_offset[m], &dm.ctx, &p, scratch);
}

// Word w of row (dj, dk) (local) of the surface mask of grid view g: its
// occupied voxels with a neighbour not occupied (surface_bits).
template <class View>
GM_HD inline uint64_t surface_body(const View& g, int64_t dj, int64_t dk, int64_t w) {
  using Row = typename View::Row;
  const GridShape& s = g.shape();
  const Row r = g.row(int32_t(s.min.j + dj), int32_t(s.min.k + dk));
  const uint64_t x = row_word(r, w);
  if (!x) return 0;
  Row nb[9];
  int q = 0;
  for (int64_t ek = -1; ek <= 1; ++ek)
    for (int64_t ej = -1; ej <= 1; ++ej) nb[q++] = g.row(int32_t(s.min.j + dj + ej), int32_t(s.min.k + dk + ek));
  return surface_bits(nb, w, s.words_per_row(), x);
}

// The normal of surface voxel `first + t` (voxel_normal), with this
// thread's slice of the scratch.
template <class View>
GM_HD inline void normal_body(const View& g, const View& surf, const NormalTables& tables, const Index3* voxels,
                              uint64_t first, uint64_t t, uint64_t* rows, normal_detail::Off* pts, Vec3* out) {
  const uint64_t n = uint64_t(tables.side) * uint64_t(tables.side);
  uint64_t* r = rows + t * 3 * n;
  out[t] = voxel_normal(g, surf, tables, voxels[first + t], r, r + n, r + 2 * n, pts + t * tables.ball);
}

// Thread t of the surface kernels: word t of a dense grid's mask, or word
// t % 64 of top-table entry t / 64 of a sparse one (written at the same
// place in the mask's bricks as in the grid's; nothing for an empty brick).
GM_HD inline void dense_surface_body(const DenseGridView& v, uint64_t t, uint64_t* mask) {
  const int64_t row = int64_t(t) / v.wpr;
  mask[t] = surface_body(v, row % v.shape_.ny, row / v.shape_.ny, int64_t(t) % v.wpr);
}
GM_HD inline void sparse_surface_body(const SparseGridView& v, uint64_t t, uint64_t* mask) {
  const int64_t e = int64_t(t >> 6), r = int64_t(t & 63);
  const uint32_t b = v.top[e];
  if (b == 0) return;
  const int64_t bw = e % v.bx, bj = (e / v.bx) % v.by, bk = e / (v.bx * v.by);
  const int64_t dj = bj * 8 + (r & 7), dk = bk * 8 + (r >> 3);
  if (dj < v.shape_.ny && dk < v.shape_.nz) mask[uint64_t(b) * 64 + uint64_t(r)] = surface_body(v, dj, dk, bw);
}

}  // namespace graspmap
