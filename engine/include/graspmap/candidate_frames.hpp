// Every candidate frame of a list of surface voxels, for the checks that run
// after the sweep on the host (fragile zones, the approach corridor).
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/pose.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// Calls visit(c, frame) for candidate c = v*R + k (voxels[v] at roll k of R,
// posed with `standoff`), in parallel over the voxels with OpenMP. `visit`
// writes its candidate's own result by index and must not throw.
template <class Visit>
void for_each_candidate_frame(const Surface& s, double leaf, const std::vector<uint32_t>& voxels, uint32_t R,
                              double standoff, int threads, const Visit& visit) {
#pragma omp parallel for num_threads(threads) schedule(dynamic, 16)
  for (int64_t v = 0; v < int64_t(voxels.size()); ++v) {
    const uint32_t si = voxels[size_t(v)];
    const Vec3 c = voxel_centre(s.voxels[si], leaf);
    for (uint32_t k = 0; k < R; ++k) visit(size_t(v) * R + k, candidate_frame(c, s.normals[si], standoff, k, R));
  }
}

}  // namespace graspmap
