// Mass, centre of mass and inertia of a rigid body made of occupied voxels:
// the exact sum of the voxel cubes (each voxel counted once), what a capture
// trial gives its free body and a wrench metric reasons with.
#pragma once

#include <cstdint>
#include <optional>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/voxel_runs.hpp"

namespace graspmap {

struct MassProperties {
  double mass = 0;            // kg
  double volume = 0;          // occupied volume, m^3
  Vec3 centre_of_mass;        // m, in the voxels' coordinates
  double inertia[3][3] = {};  // kg m^2, about the centre of mass, along the voxels' axes
};

// Moments of unit-density voxels in voxel units, relative to a reference
// corner, each scaled by an integer so that every sum is an exact integer:
// any order of summation, any split into rows, runs or threads, gives the
// same integers and so the same mass properties.
struct VoxelMoments {
  using Wide = __int128;
  Wide volume = 0;        // V
  Wide first2[3] = {};    // 2 S_a
  Wide square3[3] = {};   // 3 S_aa
  Wide product4[3] = {};  // 4 S_xy, 4 S_xz, 4 S_yz

  // Voxels a .. b - 1 of row (j, k), relative to the corner.
  void add_run(int64_t a, int64_t b, int64_t j, int64_t k);
  // `n` voxels of row (j, k) whose x (relative to the corner) sum to `sx`
  // and whose x^2 sum to `sxx`.
  void add_row(int64_t n, Wide sx, Wide sxx, int64_t j, int64_t k);
  VoxelMoments& operator+=(const VoxelMoments& o);
};

// The occupied voxels' moments about `corner`, their lowest i, j and k.
VoxelMoments voxel_moments(const VoxelRuns& voxels, Index3 corner);

// `mass` in kg when given, else `density` (kg/m^3) x the occupied volume.
// Throws std::runtime_error (one line) for no voxels, a leaf, mass or density
// that is not finite and > 0.
MassProperties mass_properties(const VoxelRuns& voxels, double leaf, std::optional<double> mass,
                               double density);
// The same from moments about `corner` (voxel_moments, or summed from a grid's rows).
MassProperties mass_properties(const VoxelMoments& moments, Index3 corner, double leaf,
                               std::optional<double> mass, double density);

}  // namespace graspmap
