// Mass, centre of mass and inertia of a rigid body made of occupied voxels:
// the exact sum of the voxel cubes (each voxel counted once), what a capture
// trial gives its free body and a wrench metric reasons with.
#pragma once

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

// `mass` in kg when given, else `density` (kg/m^3) x the occupied volume.
// Throws std::runtime_error (one line) for no voxels, a leaf, mass or density
// that is not finite and > 0.
MassProperties mass_properties(const VoxelRuns& voxels, double leaf, std::optional<double> mass,
                               double density);

}  // namespace graspmap
