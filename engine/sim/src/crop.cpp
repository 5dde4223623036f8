#include "graspmap/sim/crop.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace graspmap::sim {

namespace crop_internal {

// The voxels of the target's bounds whose centres may lie within `radius` of
// `centre` along each axis; false when that block is empty.
bool block_of(const IndexBounds& bounds, double leaf, Vec3 centre, double radius, int32_t lo[3], int32_t hi[3]) {
  if (bounds.empty) return false;
  const int32_t blo[3] = {bounds.lo.i, bounds.lo.j, bounds.lo.k}, bhi[3] = {bounds.hi.i, bounds.hi.j, bounds.hi.k};
  for (int a = 0; a < 3; ++a) {
    const double first = std::floor((centre[a] - radius) / leaf - 0.5) - 1;
    const double last = std::ceil((centre[a] + radius) / leaf - 0.5) + 1;
    lo[a] = int32_t(std::max(first, double(blo[a])));
    hi[a] = int32_t(std::min(last, double(bhi[a])));
    if (lo[a] > hi[a]) return false;
  }
  return true;
}

// One byte a voxel, twice (the crop and the merge's cover), per thread.
void require_block_size(const int32_t size[3], double radius, double leaf) {
  const double cells = double(size[0]) * size[1] * size[2];
  if (cells <= double(1 << 28)) return;
  std::ostringstream s;
  s << "the crop of radius " << radius << " m spans " << cells << " voxels of " << leaf
    << " m (at most 2^28): lower the trial parameter crop or use a larger leaf";
  throw std::runtime_error(s.str());
}

bool within(Index3 v, double leaf, Vec3 centre, double radius) {
  const Vec3 d = voxel_centre(v, leaf) - centre;
  return dot(d, d) <= radius * radius;
}

// Covered voxels of the merge, x fastest over the crop's block.
class Cover {
 public:
  explicit Cover(const CroppedVoxels& c) : c_(c), taken_(c.occupied.size(), 0) {}
  bool free(int32_t i, int32_t j, int32_t k) const { return c_.at(i, j, k) && !taken_[index(i, j, k)]; }
  bool row_free(int32_t i0, int32_t i1, int32_t j, int32_t k) const {
    for (int32_t i = i0; i < i1; ++i)
      if (!free(i, j, k)) return false;
    return true;
  }
  bool rect_free(int32_t i0, int32_t i1, int32_t j0, int32_t j1, int32_t k) const {
    for (int32_t j = j0; j < j1; ++j)
      if (!row_free(i0, i1, j, k)) return false;
    return true;
  }
  void take(int32_t i0, int32_t i1, int32_t j0, int32_t j1, int32_t k0, int32_t k1) {
    for (int32_t k = k0; k < k1; ++k)
      for (int32_t j = j0; j < j1; ++j)
        for (int32_t i = i0; i < i1; ++i) taken_[index(i, j, k)] = 1;
  }

 private:
  size_t index(int32_t i, int32_t j, int32_t k) const { return (size_t(k) * c_.size[1] + j) * c_.size[0] + i; }
  const CroppedVoxels& c_;
  std::vector<uint8_t> taken_;
};

VoxelBox grow_box(Cover& cover, const CroppedVoxels& c, int32_t i, int32_t j, int32_t k) {
  int32_t i1 = i + 1, j1 = j + 1, k1 = k + 1;
  while (i1 < c.size[0] && cover.free(i1, j, k)) ++i1;
  while (j1 < c.size[1] && cover.row_free(i, i1, j1, k)) ++j1;
  while (k1 < c.size[2] && cover.rect_free(i, i1, j, j1, k1)) ++k1;
  cover.take(i, i1, j, j1, k, k1);
  return {{c.min.i + i, c.min.j + j, c.min.k + k}, {uint32_t(i1 - i), uint32_t(j1 - j), uint32_t(k1 - k)}};
}

}  // namespace crop_internal

CroppedVoxels crop_voxels(const VoxelRuns& voxels, double leaf, Vec3 centre, double radius) {
  CroppedVoxels c;
  int32_t lo[3], hi[3];
  if (!crop_internal::block_of(voxels.bounds(), leaf, centre, radius, lo, hi)) return c;
  c.min = {lo[0], lo[1], lo[2]};
  for (int a = 0; a < 3; ++a) c.size[a] = hi[a] - lo[a] + 1;
  crop_internal::require_block_size(c.size, radius, leaf);
  c.occupied.assign(size_t(c.size[0]) * c.size[1] * c.size[2], 0);
  for (int32_t k = lo[2]; k <= hi[2]; ++k)
    for (int32_t j = lo[1]; j <= hi[1]; ++j) {
      auto [first, last] = voxels.row(j, k);
      for (const VoxelRun* r = first; r != last; ++r)
        for (int32_t i = std::max(r->i0, lo[0]); i < std::min(r->i1, hi[0] + 1); ++i) {
          if (!crop_internal::within({i, j, k}, leaf, centre, radius)) continue;
          c.occupied[(size_t(k - lo[2]) * c.size[1] + (j - lo[1])) * c.size[0] + (i - lo[0])] = 1;
          ++c.count;
        }
    }
  return c;
}

std::vector<VoxelBox> merge_into_boxes(const CroppedVoxels& crop) {
  crop_internal::Cover cover(crop);
  std::vector<VoxelBox> boxes;
  for (int32_t k = 0; k < crop.size[2]; ++k)
    for (int32_t j = 0; j < crop.size[1]; ++j)
      for (int32_t i = 0; i < crop.size[0]; ++i)
        if (cover.free(i, j, k)) boxes.push_back(crop_internal::grow_box(cover, crop, i, j, k));
  return boxes;
}

}  // namespace graspmap::sim
