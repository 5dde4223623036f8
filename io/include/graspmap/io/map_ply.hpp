// map.ply (outputs.md): binary little-endian PLY, one vertex per scored
// surface voxel in voxel order: float x y z (centre), double nx ny nz (inward
// normal), double score, uchar best_roll, double score_r0..score_r{R-1},
// uchar red green blue (viridis). Header comments "graspmap key=value".
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "graspmap/geometry.hpp"

namespace graspmap::io {

struct MapPlyData {
  double leaf = 0;
  uint32_t rolls = 0;
  std::vector<Index3> voxels;
  std::vector<Vec3> normals;
  std::vector<double> value;       // per voxel
  std::vector<uint8_t> best_roll;  // per voxel
  std::vector<double> roll_scores; // voxel*rolls + k
  std::vector<std::pair<std::string, std::string>> comments;  // key=value
};

std::string encode_map_ply(const MapPlyData& d);
void write_map_ply(const std::string& path, const MapPlyData& d);

}  // namespace graspmap::io
