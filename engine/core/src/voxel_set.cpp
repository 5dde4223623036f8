#include "graspmap/core/voxel_set.hpp"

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

}  // namespace graspmap
