// Inward surface normals (spec section 2).
#pragma once

#include <map>
#include <string>

#include "graspmap/grid.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

struct NormalParams {
  int radius = 5;  // neighbourhood half-size in voxels (--normal-radius)
};

// The estimator's name as written into every output ("normals.estimator").
const char* normal_estimator_name();

// Its effective parameters, as written into every output ("normals.params").
std::map<std::string, double> normal_estimator_params(const NormalParams& p);

// The fixed unit vector given to voxels without a defined normal (an isolated
// voxel, a one-voxel line).
Vec3 undefined_normal();

// Fills s.normals (one unit inward normal per surface voxel). Deterministic:
// identical bits for any thread count.
void estimate_normals(const OccupancyGrid& g, Surface& s, const NormalParams& p);

}  // namespace graspmap
