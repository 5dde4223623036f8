// The probes of one candidate (spec section 5): region counts, collisions and
// jaw rays. The fast path counts with row spans and popcounts on the dense
// grid; the reference path (probe_reference) tests every voxel centre of the
// box's bounding box through any occupancy oracle, e.g. liboctomap's search.
// Both share box_contains, walk_segment and the ray set-up, so they agree bit
// for bit.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/geometry.hpp"
#include "graspmap/grid.hpp"
#include "graspmap/gripper.hpp"
#include "graspmap/plugin_abi.h"
#include "graspmap/ray_walk.hpp"
#include "graspmap/sparse_grid.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// Everything about the probes that does not depend on the pose.
struct ProbeSetup {
  double leaf = 0, eps = 0;
  double width = 0, depth = 0, thickness = 0;
  Box region;
  std::vector<Box> body;
  uint32_t needs = 0;       // GM_NEEDS_* union of the selected metrics
  uint32_t ny = 1, nz = 1;  // ray grid on the region's y-z face
  std::vector<double> ray_y, ray_z;  // pair p = b*nz + c: (ray_y[p], ray_z[p])
  uint32_t pairs() const { return ny * nz; }
  uint32_t rays() const { return (needs & (GM_NEEDS_RAYS | GM_NEEDS_NORMALS)) ? 2 * ny * nz : 0; }
  gm_metric_context context() const;
};

ProbeSetup make_probe_setup(const Gripper& g, double leaf, uint32_t needs);

// Integer terms of a candidate without the ray array (what outputs keep).
struct ProbeTerms {
  uint32_t region_total = 0, region_occupied = 0, collisions = 0, rays = 0;
  uint32_t hits = 0, hits_left = 0, hits_right = 0, hits_with_normal = 0;
  bool operator==(const ProbeTerms& o) const;
};
ProbeTerms terms_of(const gm_probes& p);

// The axis-aligned index range of the voxel centres a posed box can contain.
struct IndexRange {
  int64_t lo[3], hi[3];
};
IndexRange box_index_range(const Box& b, const Frame& f, double h, double eps);

// The centres of row (j, k) inside a posed box form one interval [i0, i1],
// searched within [lo, hi]; empty when i0 > i1. Exact: ends are confirmed
// with box_contains' own comparisons.
void row_interval(const Box& b, const Frame& f, double h, double eps, int32_t j, int32_t k,
                  int64_t lo, int64_t hi, int64_t& i0, int64_t& i1);

// A coarse occupancy summary of a grid: one flag per 8x8x8 brick (aligned
// to the grid's minimum corner) and its 3D summed-volume table, so that "does
// this index box hold any occupied voxel?" is 8 lookups. Collisions only
// count occupied voxels, so a body box (or a brick layer of it) whose index
// range meets no occupied brick is skipped without changing any term.
// Memory: about 4 bytes per brick, 1/128 of the dense grid's bits. Over a
// sparse grid the bricks are 64 voxels long in x (kSparseShiftX): one flag
// per sparse brick, so the index costs what the sparse top table does
// (1/128 of the dense bytes) instead of 1/16; y and z stay 8 (kShift), the
// brick layers the probes step through.
class BrickIndex {
 public:
  static constexpr int kShift = 3;  // 8 voxels per brick edge (y, z; x of a dense grid)
  static constexpr int kSparseShiftX = 6;
  BrickIndex() = default;
  template <class G>
  explicit BrickIndex(const G& g);
  // Bytes of the index over `shape` with bricks 2^x_shift voxels long in x.
  static uint64_t bytes_for(const GridShape& shape, int x_shift);
  // True when some voxel of [i0,i1] x [j0,j1] x [k0,k1] (world indices,
  // inclusive) may be occupied: exact "false" means none is.
  bool any(int64_t i0, int64_t i1, int64_t j0, int64_t j1, int64_t k0, int64_t k1) const;
  uint64_t bytes() const { return sat_.size() * sizeof(uint32_t); }
  bool empty() const { return sat_.empty(); }

 private:
  Index3 min_;
  int xs_ = kShift;                      // x shift of the bricks
  int64_t nx_ = 0, ny_ = 0, nz_ = 0;     // grid extent in voxels
  int64_t bx_ = 0, by_ = 0, bz_ = 0;     // bricks per axis
  std::vector<uint32_t> sat_;            // (bx+1)(by+1)(bz+1), inclusive prefix counts
  uint32_t at(int64_t x, int64_t y, int64_t z) const {
    return sat_[size_t((z * (by_ + 1) + y) * (bx_ + 1) + x)];
  }
};

// What one call of probe_fast touched (for `graspmap bench`; counted only
// when a ProbeStats is passed).
struct ProbeStats {
  uint64_t candidates = 0;
  uint64_t rows = 0;         // grid rows visited (j, k)
  uint64_t box_rows = 0;     // row intervals solved
  uint64_t tests = 0;        // exact membership tests (three slab comparisons each)
  uint64_t span_words = 0;   // 64-bit words popcounted
  uint64_t brick_queries = 0;
  uint64_t ray_cells = 0;    // lattice cells visited by jaw rays (one word read each)
  uint64_t surface_lookups = 0;  // hit cells looked up among the surface voxels
};

// Fills `out` (and `rays`, 2P entries when rays are needed) for one pose.
// `bricks` (optional, built from the same grid) lets body boxes that hang in
// free space be skipped; every term is identical with or without it. For
// either layout (OccupancyGrid, SparseGrid): the same terms.
template <class G>
void probe_fast(const G& g, const Surface& s, const ProbeSetup& setup,
                const Frame& f, gm_probes& out, gm_ray* rays, const BrickIndex* bricks = nullptr,
                ProbeStats* stats = nullptr);

// Shared by both paths: evaluates the jaw rays through `occupied` (`g`
// only for the surface lookup of a hit cell).
template <class G, class Occupied>
void probe_rays(const Surface& s, const G& g, const ProbeSetup& setup,
                const Frame& f, Occupied&& occupied, gm_probes& out, gm_ray* rays);

// The plain, slow path: every centre of each box's bounding range is looked
// up through `occupied` (one liboctomap search each with OctreeOracle) and
// then tested with box_contains, one by one, as the 2021 engine walked its
// octree; rays make one lookup per visited cell.
template <class G, class Occupied>
void probe_reference(const G& surface_grid, const Surface& s,
                     const ProbeSetup& setup, const Frame& f, Occupied&& occupied,
                     gm_probes& out, gm_ray* rays);

// ---- implementation of the templates ------------------------------------

double contact_angle_deg(const Vec3& n, const Vec3& u);

template <class G, class Occupied>
void probe_rays(const Surface& s, const G& g, const ProbeSetup& setup,
                const Frame& f, Occupied&& occupied, gm_probes& out, gm_ray* rays) {
  const uint32_t P = setup.pairs();
  const double W = setup.width;
  out.rays = 2 * P;
  out.hits = out.hits_left = out.hits_right = out.hits_with_normal = 0;
  out.ray = rays;
  const bool want_normals = (setup.needs & GM_NEEDS_NORMALS) != 0;
  for (uint32_t p = 0; p < P; ++p) {
    const double yb = setup.ray_y[p], zc = setup.ray_z[p];
    const Vec3 L = frame_point(f, -W / 2, yb, zc), R = frame_point(f, W / 2, yb, zc);
    for (int side = 0; side < 2; ++side) {
      gm_ray& r = rays[2 * p + side];
      r = gm_ray{};
      RayHit h = side == 0 ? walk_segment(L, R, setup.leaf, occupied)
                           : walk_segment(R, L, setup.leaf, occupied);
      if (!h.hit) continue;
      r.hit = 1;
      double depth = h.t * W;
      r.depth = depth < 0 ? 0 : (depth > W ? W : depth);
      ++out.hits;
      ++(side == 0 ? out.hits_left : out.hits_right);
      int64_t idx = s.find(g, h.cell.i, h.cell.j, h.cell.k);
      if (idx >= 0) {
        r.has_normal = 1;
        ++out.hits_with_normal;
        if (want_normals) r.angle_deg = contact_angle_deg(s.normals[size_t(idx)], f.x);
      }
    }
  }
}

template <class G, class Occupied>
void probe_reference(const G& g, const Surface& s, const ProbeSetup& setup,
                     const Frame& f, Occupied&& occupied, gm_probes& out, gm_ray* rays) {
  out = gm_probes{};
  const double h = setup.leaf, eps = setup.eps;
  const bool body = (setup.needs & GM_NEEDS_BODY) != 0;
  auto scan = [&](const Box& b, bool is_region) {
    IndexRange r = box_index_range(b, f, h, eps);
    for (int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
      for (int64_t j = r.lo[1]; j <= r.hi[1]; ++j)
        for (int64_t i = r.lo[0]; i <= r.hi[0]; ++i) {
          const double qx = voxel_centre(int32_t(i), h), qy = voxel_centre(int32_t(j), h),
                       qz = voxel_centre(int32_t(k), h);
          // Search first, as the octree-walking engine did: every centre of
          // the bounding box costs one lookup, inside the box or not.
          const bool occ = occupied(int32_t(i), int32_t(j), int32_t(k));
          if (!box_contains(b, f, eps, qx, qy, qz)) continue;
          if (is_region) {
            ++out.region_total;
            if (occ) ++out.region_occupied;
            continue;
          }
          // Body: outside the region, and counted by the first box holding it.
          if (box_contains(setup.region, f, eps, qx, qy, qz)) continue;
          bool earlier = false;
          for (const Box& e : setup.body) {
            if (&e == &b) break;
            if (box_contains(e, f, eps, qx, qy, qz)) {
              earlier = true;
              break;
            }
          }
          if (!earlier && occ) ++out.collisions;
        }
  };
  scan(setup.region, true);
  if (body)
    for (const Box& b : setup.body) scan(b, false);
  if (setup.rays()) probe_rays(s, g, setup, f, occupied, out, rays);
}

}  // namespace graspmap
