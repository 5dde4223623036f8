// What the rest of the engine sees of the cuda backend beyond its sweep
// (backend.hpp): whether it was built, and the target's surface prepared on
// the device.
#pragma once

#include "graspmap/grid_layout.hpp"
#include "graspmap/normals.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// True when this graspmap was built with the CUDA backend (nvcc found).
bool cuda_built();

// The surface voxels and their normals computed on the device (the same
// voxels as extract_surface and the same normals as estimate_normals);
// throws Interrupted once p.cancel is set.
Surface prepare_surface_cuda(const Grid& g, const NormalParams& p);

}  // namespace graspmap
