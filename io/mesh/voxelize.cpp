// The mesh voxeliser: exact shell by triangle-box overlap, then inside/outside
// by the generalised winding number, brick by brick. See graspmap/io/mesh.hpp
// for the rule, docs/readers.md for the memory model and voxelize_internal.hpp
// for the phases, which this file runs in order.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/memory_budget.hpp"
#include "graspmap/io/mesh.hpp"
#include "graspmap/io/winding.hpp"
#include "voxelize_internal.hpp"

namespace graspmap::io {

namespace voxelize_internal {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// The vertices in cell units and the non-degenerate triangles; `lo`/`hi`
// their bounds in cell units. Throws on a vertex that is not finite, a
// triangle naming a vertex that does not exist, and a mesh of degenerate
// triangles only.
CellMesh cell_mesh(const TriMesh& mesh, const VoxelizeOptions& opt, VoxelizeStats& st, double lo[3], double hi[3]);
// The grid: the cells from floor(lo) to floor(hi), in bricks. Throws where it
// leaves the OctoMap key range.
void size_grid(const double lo[3], const double hi[3], const VoxelizeOptions& opt, CellMesh& cm, Bricks& g);
// The triangles' corners in cell units from the grid's low corner (small
// numbers keep the winding number's rounding small).
std::vector<Vec3> grid_corners(const CellMesh& cm);
// Orientation, classification and the region passes: g.inside and the
// states of the bricks the surface does not touch.
void fill_interior(const CellMesh& cm, Bricks& g, const VoxelizeOptions& opt, VoxelizeStats& st);

}  // namespace
}  // namespace voxelize_internal

VoxelizeStats voxelize_mesh(const TriMesh& mesh, const VoxelizeOptions& opt,
                            const std::function<void(const Index3&, uint32_t)>& run,
                            std::vector<VoxelLabel>* labels) {
  using namespace voxelize_internal;
  const auto t0 = Clock::now();
  const double h = opt.leaf;
  if (!(h > 0 && std::isfinite(h))) throw std::invalid_argument(opt.what + ": leaf size must be finite and > 0");
  VoxelizeStats st;
  st.triangles = mesh.triangles.size();
  double lo[3], hi[3];
  CellMesh cm = cell_mesh(mesh, opt, st, lo, hi);
  Bricks g;
  size_grid(lo, hi, opt, cm, g);
  st.nx = g.n[0], st.ny = g.n[1], st.nz = g.n[2];
  st.bricks = g.count;
  const std::string what = opt.what + " at leaf " + num(h) + " m (" + std::to_string(g.n[0]) + " x " +
                           std::to_string(g.n[1]) + " x " + std::to_string(g.n[2]) + " voxels to classify)";
  // Per brick: its state, and at the peak (the region passes) a node offset
  // and a union-find parent; per triangle the orientation pass (welded
  // corners, edges, adjacency: about 256 bytes) and the tree. The bricks the
  // surface touches are counted next.
  const uint64_t per_brick = 4 + (opt.fill ? 8 + 4 + 1 : 0);
  const uint64_t base_bytes = g.count * per_brick + uint64_t(cm.u.size()) * sizeof(Vec3) +
                              (opt.fill ? WindingNumber::bytes_for(cm.good.size()) + cm.good.size() * 256 : 0);
  st.work_bytes = base_bytes;
  require_memory(st.work_bytes, what);
  g.top.assign(size_t(g.count), kOutside);

  st.surface_bricks = mark_surface_bricks(cm, g);
  // Each surface brick: shell and inside masks (1 KiB) and, in the region
  // passes, about two components of 512 bytes.
  st.work_bytes = base_bytes + st.surface_bricks * (opt.fill ? 2048 : 512);
  require_memory(st.work_bytes, what);
  g.shell.assign(g.slot_brick.size() * kWords, 0);
  ShellLabels lab(opt.want_labels && labels ? omp_get_max_threads() : 0);
  st.shell = rasterise_shell(cm, g, lab, opt.what);
  st.seconds_shell = since(t0);

  if (opt.fill) fill_interior(cm, g, opt, st);
  st.inside = count_inside(g);
  st.occupied = st.shell + st.inside;
  emit_runs(g, cm.L, run);
  if (labels && opt.want_labels) collect_labels(lab, g, cm.L, *labels);
  st.seconds = since(t0);
  return st;
}

namespace voxelize_internal {
namespace {

CellMesh cell_mesh(const TriMesh& mesh, const VoxelizeOptions& opt, VoxelizeStats& st, double lo[3], double hi[3]) {
  const double h = opt.leaf;
  CellMesh cm{mesh, std::vector<Vec3>(mesh.vertices.size()), {}, {0, 0, 0}};
  std::vector<Vec3>& u = cm.u;
  for (size_t v = 0; v < u.size(); ++v) {
    const Vec3& p = mesh.vertices[v];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      throw std::runtime_error(opt.what + ": vertex " + std::to_string(v) + " is NaN or infinite");
    u[v] = {p.x / h, p.y / h, p.z / h};
  }
  std::vector<uint32_t>& good = cm.good;
  good.reserve(mesh.triangles.size());
  for (int ax = 0; ax < 3; ++ax) lo[ax] = INFINITY, hi[ax] = -INFINITY;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tr = mesh.triangles[t];
    if (tr[0] >= u.size() || tr[1] >= u.size() || tr[2] >= u.size())
      throw std::runtime_error(opt.what + ": triangle " + std::to_string(t) + " names a vertex that does not exist");
    Vec3 a = u[tr[0]], b = u[tr[1]], c = u[tr[2]];
    Vec3 f0 = b - a, f1 = c - b, f2 = a - c;
    double scale = dot(f0, f0) + dot(f1, f1) + dot(f2, f2);
    if (!(norm(cross(f0, f1)) > 1e-12 * scale) || scale == 0) {
      ++st.degenerate;
      continue;
    }
    good.push_back(uint32_t(t));
    for (const Vec3& p : {a, b, c})
      for (int ax = 0; ax < 3; ++ax) lo[ax] = std::min(lo[ax], p[ax]), hi[ax] = std::max(hi[ax], p[ax]);
  }
  if (good.empty())
    throw std::runtime_error(opt.what + ": all " + std::to_string(st.triangles) +
                             " triangles are degenerate (zero area); nothing to voxelise");
  return cm;
}

void size_grid(const double lo[3], const double hi[3], const VoxelizeOptions& opt, CellMesh& cm, Bricks& g) {
  const double h = opt.leaf;
  for (int ax = 0; ax < 3; ++ax) {
    double l = std::floor(lo[ax]), u1 = std::floor(hi[ax]);
    if (!(l >= -32768 && u1 <= 32767))
      throw std::runtime_error(opt.what + ": at leaf " + num(h) + " m the mesh spans voxel indices " + num(l) + " .. " +
                               num(u1) + " along " + "xyz"[ax] +
                               ", outside the OctoMap key range -32768 .. 32767; use a coarser leaf");
    cm.L[ax] = int64_t(l);
    g.n[ax] = int64_t(u1) - cm.L[ax] + 1;
  }
  g.bx = (g.n[0] + 63) / 64, g.by = (g.n[1] + 7) / 8, g.bz = (g.n[2] + 7) / 8;
  g.count = uint64_t(g.bx) * uint64_t(g.by) * uint64_t(g.bz);
}

std::vector<Vec3> grid_corners(const CellMesh& cm) {
  const int64_t* L = cm.L;
  std::vector<Vec3> corners;
  corners.reserve(cm.good.size() * 3);
  for (uint32_t t : cm.good)
    for (int v = 0; v < 3; ++v) {
      const Vec3 p = cm.u[cm.mesh.triangles[t][size_t(v)]];
      corners.push_back({p.x - double(L[0]), p.y - double(L[1]), p.z - double(L[2])});
    }
  return corners;
}

void fill_interior(const CellMesh& cm, Bricks& g, const VoxelizeOptions& opt, VoxelizeStats& st) {
  const auto t1 = Clock::now();
  std::vector<Vec3> corners = grid_corners(cm);
  st.flipped_triangles = orient(corners, opt.what);
  const WindingNumber wn(std::move(corners));
  const Winding wabs{wn, opt.winding_threshold, opt.refine_band};
  classify(g, wabs, st);
  st.seconds_winding = since(t1);
  const auto t2 = Clock::now();
  drop_open_regions(g, wabs, opt.min_region_winding, st);
  st.pocket_voxels = fill_enclosed_pockets(g);
  st.seconds_regions = since(t2);
}

}  // namespace
}  // namespace voxelize_internal

}  // namespace graspmap::io
