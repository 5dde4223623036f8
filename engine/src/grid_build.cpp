#include "graspmap/grid_build.hpp"

#include <stdexcept>
#include <string>

namespace graspmap {

GridShape shape_with_margin(const IndexBounds& b, int32_t margin) {
  GridShape s;
  if (b.empty) return s;
  int64_t lo[3] = {int64_t(b.lo.i) - margin, int64_t(b.lo.j) - margin, int64_t(b.lo.k) - margin};
  int64_t hi[3] = {int64_t(b.hi.i) + margin, int64_t(b.hi.j) + margin, int64_t(b.hi.k) + margin};
  for (int a = 0; a < 3; ++a)
    if (lo[a] < INT32_MIN || hi[a] > INT32_MAX)
      throw std::runtime_error("the target's voxel indices with the gripper margin exceed the 32-bit index range; use a coarser leaf size");
  s.min = {int32_t(lo[0]), int32_t(lo[1]), int32_t(lo[2])};
  s.nx = hi[0] - lo[0] + 1;
  s.ny = hi[1] - lo[1] + 1;
  s.nz = hi[2] - lo[2] + 1;
  return s;
}

GridShape checked_shape(const VoxelSet& set, int32_t margin) {
  IndexBounds b = bounds_of(set);
  if (b.empty) throw std::runtime_error("the target has no occupied voxel");
  GridShape s = shape_with_margin(b, margin);
  // Guard the multiplication itself before asking for memory.
  long double words = (long double)s.words_per_row() * (long double)s.ny * (long double)s.nz;
  if (words * 8.0L > 1.0e18L)
    throw std::runtime_error("the dense grid would need more than 10^18 bytes; use a coarser leaf size");
  return s;
}

OccupancyGrid build_grid(const VoxelSet& set, int32_t margin) {
  GridShape s = checked_shape(set, margin);
  require_memory(s.bytes(), "the dense occupancy grid (" + std::to_string(s.nx) + " x " +
                                std::to_string(s.ny) + " x " + std::to_string(s.nz) + " voxels)");
  OccupancyGrid g(set.leaf, s);
  fill_boxes(g, set);
  return g;
}

}  // namespace graspmap
