// A reader's sink that collects what it emits into a VoxelSet: the leaf,
// one box per add_box call and the info keys (labels are not collected).
#pragma once

#include "graspmap/plugin_abi.h"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::io {

// The returned sink writes into `set`, which must outlive every call on it.
gm_voxel_sink voxel_set_sink(VoxelSet& set);

}  // namespace graspmap::io
