#include "graspmap/core/voxel_runs.hpp"

#include <algorithm>
#include <tuple>

namespace graspmap {

namespace voxel_runs_internal {

bool before(const VoxelRun& a, const VoxelRun& b) {
  return std::tie(a.k, a.j, a.i0, a.i1) < std::tie(b.k, b.j, b.i0, b.i1);
}

// Joins overlapping or touching runs of one row (the input is sorted).
std::vector<VoxelRun> merged(const std::vector<VoxelRun>& sorted) {
  std::vector<VoxelRun> out;
  for (const VoxelRun& r : sorted) {
    if (!out.empty() && out.back().k == r.k && out.back().j == r.j && r.i0 <= out.back().i1) {
      out.back().i1 = std::max(out.back().i1, r.i1);
      continue;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace voxel_runs_internal

VoxelRuns::VoxelRuns(const VoxelSet& set) {
  std::vector<VoxelRun> all;
  for (const VoxelBox& b : set.boxes)
    for (uint32_t dk = 0; dk < b.size[2]; ++dk)
      for (uint32_t dj = 0; dj < b.size[1]; ++dj)
        all.push_back({int32_t(b.min.k + int64_t(dk)), int32_t(b.min.j + int64_t(dj)), b.min.i,
                       int32_t(b.min.i + int64_t(b.size[0]))});
  std::sort(all.begin(), all.end(), voxel_runs_internal::before);
  runs_ = voxel_runs_internal::merged(all);
  for (const VoxelRun& r : runs_) voxels_ += uint64_t(int64_t(r.i1) - r.i0);
  bounds_ = bounds_of(set);
}

std::pair<const VoxelRun*, const VoxelRun*> VoxelRuns::row(int32_t j, int32_t k) const {
  auto row_less = [](const VoxelRun& r, std::pair<int32_t, int32_t> kj) {
    return std::tie(r.k, r.j) < std::tie(kj.first, kj.second);
  };
  auto row_greater = [](std::pair<int32_t, int32_t> kj, const VoxelRun& r) {
    return std::tie(kj.first, kj.second) < std::tie(r.k, r.j);
  };
  auto first = std::lower_bound(runs_.begin(), runs_.end(), std::make_pair(k, j), row_less);
  auto last = std::upper_bound(first, runs_.end(), std::make_pair(k, j), row_greater);
  return {runs_.data() + (first - runs_.begin()), runs_.data() + (last - runs_.begin())};
}

bool VoxelRuns::occupied(Index3 v) const {
  auto [first, last] = row(v.j, v.k);
  for (const VoxelRun* r = first; r != last; ++r)
    if (v.i >= r->i0 && v.i < r->i1) return true;
  return false;
}

}  // namespace graspmap
