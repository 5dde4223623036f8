#include "graspmap/voxel_set.hpp"

#include <algorithm>
#include <stdexcept>

namespace graspmap {

uint32_t VoxelSet::label_id(const std::string& name) {
  for (uint32_t i = 0; i < label_names.size(); ++i)
    if (label_names[i] == name) return i;
  label_names.push_back(name);
  return uint32_t(label_names.size() - 1);
}

void VoxelSet::merge_voxels(const VoxelSet& other) {
  boxes.insert(boxes.end(), other.boxes.begin(), other.boxes.end());
  std::vector<uint32_t> remap;
  for (const std::string& n : other.label_names) remap.push_back(label_id(n));
  for (const VoxelLabelEntry& e : other.labels) labels.push_back({e.voxel, remap[e.label]});
}

IndexBounds bounds_of(const VoxelSet& set) {
  IndexBounds b;
  for (const VoxelBox& v : set.boxes) {
    Index3 hi{int32_t(int64_t(v.min.i) + v.size[0] - 1), int32_t(int64_t(v.min.j) + v.size[1] - 1),
              int32_t(int64_t(v.min.k) + v.size[2] - 1)};
    if (b.empty) {
      b.lo = v.min;
      b.hi = hi;
      b.empty = false;
      continue;
    }
    b.lo = {std::min(b.lo.i, v.min.i), std::min(b.lo.j, v.min.j), std::min(b.lo.k, v.min.k)};
    b.hi = {std::max(b.hi.i, hi.i), std::max(b.hi.j, hi.j), std::max(b.hi.k, hi.k)};
  }
  return b;
}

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
