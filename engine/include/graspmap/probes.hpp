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

// Fills `out` (and `rays`, 2P entries when rays are needed) for one pose.
void probe_fast(const OccupancyGrid& g, const Surface& s, const ProbeSetup& setup,
                const Frame& f, gm_probes& out, gm_ray* rays);

// Shared by both paths: evaluates the jaw rays through `occupied`.
template <class Occupied>
void probe_rays(const Surface& s, const OccupancyGrid& g, const ProbeSetup& setup,
                const Frame& f, Occupied&& occupied, gm_probes& out, gm_ray* rays);

// The plain, slow path: every centre of each box's bounding range is tested
// with box_contains and looked up through `occupied` one by one.
template <class Occupied>
void probe_reference(const OccupancyGrid& surface_grid, const Surface& s,
                     const ProbeSetup& setup, const Frame& f, Occupied&& occupied,
                     gm_probes& out, gm_ray* rays);

// ---- implementation of the templates ------------------------------------

double contact_angle_deg(const Vec3& n, const Vec3& u);

template <class Occupied>
void probe_rays(const Surface& s, const OccupancyGrid& g, const ProbeSetup& setup,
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

template <class Occupied>
void probe_reference(const OccupancyGrid& g, const Surface& s, const ProbeSetup& setup,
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
          if (!box_contains(b, f, eps, qx, qy, qz)) continue;
          if (is_region) {
            ++out.region_total;
            if (occupied(int32_t(i), int32_t(j), int32_t(k))) ++out.region_occupied;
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
          if (!earlier && occupied(int32_t(i), int32_t(j), int32_t(k))) ++out.collisions;
        }
  };
  scan(setup.region, true);
  if (body)
    for (const Box& b : setup.body) scan(b, false);
  if (setup.rays()) probe_rays(s, g, setup, f, occupied, out, rays);
}

}  // namespace graspmap
