// The device behind --backend cuda: the target's grid, surface and gripper
// uploaded once, then candidates scored in batches by the kernels of
// sweep_kernels.hpp. Embree-style: a small interface, explicit upload step,
// errors reported as one-line exceptions on the host side.
//
// Two implementations: the CUDA device (cuda_device.cu, built when CMake
// finds nvcc) and an emulated device that runs the same kernel bodies on the host
// with OpenMP (GRASPMAP_CUDA_EMULATE=1): how CI, which has no GPU, runs the
// whole cuda backend path, batching and fallbacks included.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "backends/cuda/cuda_backend.hpp"
#include "backends/cuda/sweep_kernels.hpp"
#include "graspmap/grid_layout.hpp"
#include "graspmap/normal_core.hpp"

namespace graspmap {

// Host data to upload. Pointers must stay valid while the device is in use.
struct SweepUpload {
  // The grid: dense words (row-major, wpr words a row), or the sparse top
  // table and bricks (sparse_grid.hpp).
  bool sparse = false;
  DenseGridView dense;
  SparseGridView sparse_view;
  uint64_t nwords = 0, ntop = 0;
  // The probes' brick index (sat == nullptr: none).
  BrickView bricks;
  uint64_t nsat = 0;
  // Surface voxels, sorted keys and normals.
  const Index3* surface_voxels = nullptr;
  const uint64_t* keys = nullptr;
  const Vec3* normals = nullptr;
  uint64_t nsurface = 0;
  // The swept voxels (surface indices) and rolls.
  const uint32_t* voxels = nullptr;
  uint64_t nvoxels = 0;
  uint32_t rolls = 1;
  double standoff = 0, leaf = 0;
  std::vector<double> roll_cos, roll_sin;
  // The gripper and the rays.
  BoxSet boxes;
  RaySet rays;  // host ray_y / ray_z
  uint32_t nrays = 0;  // rays per candidate, 0: none walked
  // The metrics evaluated on the device.
  gm_metric_context ctx{};
  std::vector<uint32_t> formula, param_offset;
  std::vector<double> params;
};

// Where each uploaded array lives: host memory for the emulation, device
// memory for CUDA.
struct SweepPointers {
  const uint64_t* words = nullptr;
  const uint32_t* top = nullptr;
  const uint32_t* sat = nullptr;
  const Index3* surface_voxels = nullptr;
  const uint64_t* keys = nullptr;
  const Vec3* normals = nullptr;
  const uint32_t* voxels = nullptr;
  const double* roll_cos = nullptr;
  const double* roll_sin = nullptr;
  const BoxSet* boxes = nullptr;
  const double* ray_y = nullptr;
  const double* ray_z = nullptr;
  const uint32_t* formula = nullptr;
  const double* params = nullptr;
  const uint32_t* param_offset = nullptr;
};

// The grid view of an upload over the arrays at `p`.
inline DenseGridView dense_view_at(const SweepUpload& u, const SweepPointers& p) {
  DenseGridView v = u.dense;
  v.words = p.words;
  return v;
}
inline SparseGridView sparse_view_at(const SweepUpload& u, const SweepPointers& p) {
  SparseGridView v = u.sparse_view;
  v.top = p.top;
  v.words = p.words;
  return v;
}

// f(the upload's grid view over the arrays at p): the one place that
// branches on the layout (both views have `words`, so f can re-point them).
template <class F>
void visit_grid_view(const SweepUpload& u, const SweepPointers& p, F&& f) {
  if (u.sparse)
    f(sparse_view_at(u, p));
  else
    f(dense_view_at(u, p));
}

// The kernel arguments of an upload whose arrays are at `p` (outputs unset).
template <class View>
CandidateArgs<View> candidate_args(const SweepUpload& u, const SweepPointers& p, const View& grid) {
  CandidateArgs<View> a;
  a.grid = grid;
  a.bricks = u.bricks;
  a.bricks.sat = u.bricks.sat ? p.sat : nullptr;
  a.surface = {p.keys, u.nsurface, p.normals};
  a.boxes = p.boxes;
  a.rays = u.rays;
  a.rays.ray_y = p.ray_y;
  a.rays.ray_z = p.ray_z;
  a.nrays = u.nrays;
  a.nscratch = u.nrays > 2 ? u.nrays : 2;
  a.poses = {p.voxels, p.surface_voxels, p.roll_cos, p.roll_sin, u.rolls, u.standoff, u.leaf};
  a.metrics = {u.ctx, uint32_t(u.formula.size()), p.formula, p.params, p.param_offset};
  return a;
}

class SweepDevice {
 public:
  virtual ~SweepDevice() = default;
  // "NVIDIA H100 80GB HBM3, sm_90, 79.1 GiB" or "emulated on the host".
  virtual std::string describe() const = 0;
  // Device memory free for batches now.
  virtual uint64_t free_bytes() const = 0;
  // Grid only (enough for surface_mask), or everything for run().
  virtual void upload(const SweepUpload& u) = 0;
  // Candidates [first, first + count): their terms, the device metrics'
  // scores (metric-major, nmetrics * count) and, when `rays` is not null,
  // their rays (count * nrays), into host arrays.
  virtual void run(uint64_t first, uint64_t count, ProbeTerms* terms, double* scores, gm_ray* rays) = 0;
  // The uploaded grid's surface mask, word for word in the grid's layout
  // (dense: nwords words; sparse: one brick of words per stored brick).
  virtual std::vector<uint64_t> surface_mask() = 0;
  // The normals of surface voxels [first, first + count) of the uploaded
  // surface (voxel_normal over the grid and its surface mask, computed by
  // surface_mask() if not yet), with tables `t` (host pointers).
  virtual void normals(const NormalTables& t, uint64_t first, uint64_t count, Vec3* out) = 0;
};

// Bytes of device scratch voxel_normal needs per voxel for tables `t`.
inline uint64_t normal_scratch_bytes(const NormalTables& t) {
  return uint64_t(3 * t.side * t.side) * 8 + uint64_t(t.ball) * sizeof(normal_detail::Off);
}

// The CUDA device, or throws one line saying why there is none.
std::unique_ptr<SweepDevice> open_cuda_device();
// The host emulation of the same kernels.
std::unique_ptr<SweepDevice> open_emulated_device();
// GRASPMAP_CUDA_EMULATE=1: the emulation; otherwise the CUDA device.
std::unique_ptr<SweepDevice> open_sweep_device();

// The grid part of an upload (views into g, which must outlive it).
SweepUpload grid_upload(const Grid& g);
// Surface voxels of the grid in `u` from its mask (voxel order, as
// extract_surface gives them).
Surface surface_from_mask(const SweepUpload& u, const std::vector<uint64_t>& mask);

}  // namespace graspmap
