// The binvox voxel format (Patrick Min's binvox, the thesis's intermediate
// step before binvox2bt): an ASCII header
//   #binvox 1 / dim D0 D1 D2 / translate tx ty tz / scale s / data
// then run-length pairs (value byte, count byte). Voxel (x, y, z) has linear
// index x*D1*D2 + z*D2 + y (y fastest), edge h = s / max(D); its centre is
// translate + ((x,y,z) + 1/2) h, and it lands in the spec cell floor(centre/h)
// (double), so a grid whose translate is a multiple of h keeps its lattice.
#pragma once

#include <string>

#include "graspmap/plugin_abi.h"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::io {

struct BinvoxInfo {
  int64_t dim[3] = {0, 0, 0};  // x, y, z extents
  double translate[3] = {0, 0, 0};
  double scale = 0, leaf = 0;
  uint64_t occupied = 0;
};

// Parses the bytes (`name` for messages) and sends occupied voxels to the sink
// as x runs; throws std::runtime_error with one line on a malformed file.
BinvoxInfo read_binvox(const std::string& name, const std::string& bytes, const gm_voxel_sink& sink);

}  // namespace graspmap::io
