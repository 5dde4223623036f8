// The occupied voxels' mass moments (mass_properties.hpp) summed from a
// grid's words rather than from sorted voxel runs: each word gives its count
// and, by bit-sliced popcounts, the sums of its voxels' x and x^2. The sums
// are exact integers, so any split between threads gives the same moments
// as the runs of the same voxels, hence the same mass properties.
#pragma once

#include "graspmap/core/mass_properties.hpp"
#include "graspmap/grid_layout.hpp"

namespace graspmap {

// Moments about `corner` (the occupied voxels' lowest i, j and k, as
// mass_properties expects), over `threads` threads (0: every core).
VoxelMoments occupied_moments(const Grid& grid, Index3 corner, int threads);

}  // namespace graspmap
