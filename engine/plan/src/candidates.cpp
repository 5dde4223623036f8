#include <cmath>

#include "graspmap/plan/plan_refused.hpp"
#include "plan_internal.hpp"

namespace graspmap::plan_detail {

namespace {

bool inside(const Box& roi, const Vec3& c) {
  return !(c.x < roi.lo.x || c.y < roi.lo.y || c.z < roi.lo.z || c.x > roi.hi.x || c.y > roi.hi.y ||
           c.z > roi.hi.z);
}

}  // namespace

std::vector<uint32_t> voxels_in_roi(const PreparedTarget& t, const std::optional<Box>& roi) {
  std::vector<uint32_t> v;
  const Surface& s = t.surface;
  for (uint32_t i = 0; i < s.voxels.size(); ++i)
    if (!roi || inside(*roi, voxel_centre(s.voxels[i], t.leaf))) v.push_back(i);
  if (v.empty()) throw PlanRefused(roi ? PlanRefused::Reason::NoSurfaceVoxelInRoi : PlanRefused::Reason::NoSurfaceVoxel);
  return v;
}

// The surface voxel at `p`. The point must lie in the grid, where every
// candidate lies: beyond it the voxel index would not even fit 32 bits
// (1e30), and a nearest surface voxel far away helps nobody.
uint32_t surface_voxel_at(const PreparedTarget& t, const Vec3& p) {
  const double h = t.leaf;
  const GridShape& g = t.grid.shape();
  const Vec3 lo{double(g.min.i) * h, double(g.min.j) * h, double(g.min.k) * h};
  const Vec3 hi{double(int64_t(g.min.i) + g.nx) * h, double(int64_t(g.min.j) + g.ny) * h,
                double(int64_t(g.min.k) + g.nz) * h};
  if (!(p.x >= lo.x && p.x < hi.x && p.y >= lo.y && p.y < hi.y && p.z >= lo.z && p.z < hi.z))
    throw PointOutsideGrid(lo, hi);
  const Surface& s = t.surface;
  const Index3 v{int32_t(cell_of(p.x, h)), int32_t(cell_of(p.y, h)), int32_t(cell_of(p.z, h))};
  const int64_t idx = s.find(t.grid, v.i, v.j, v.k);
  if (idx >= 0) return uint32_t(idx);
  double best = INFINITY;
  Index3 nearest{};
  for (const Index3& q : s.voxels) {
    const double d = norm(voxel_centre(q, h) - p);
    if (d < best) best = d, nearest = q;
  }
  throw PointNotOnSurface(voxel_centre(nearest, h));
}

}  // namespace graspmap::plan_detail
