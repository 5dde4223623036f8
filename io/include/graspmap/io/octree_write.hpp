// Writing voxel sets as OctoMap files, set by key (spec section 1: key =
// index + 32768, never through float coordinates), through AtomicFile.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap::io {

// A ColorOcTree .ot (the map.ot of outputs.md) that octovis and liboctomap
// read: one occupied depth-16 leaf per voxel with its colour. Leaves are set
// with lazy evaluation and inner nodes updated once at the end, so the tree
// neither prunes nor averages leaf colours. `colours` has one entry per
// voxel. An empty set is written as a single free leaf at index (0,0,0):
// liboctomap reads an .ot without nodes past its end. Throws
// std::runtime_error for an index outside [-32768, 32767], a bad leaf size
// or a failed write.
void write_color_octree(const std::string& path, double leaf, const std::vector<Index3>& voxels,
                        const std::vector<std::array<uint8_t, 3>>& colours);
// The same bytes in memory (`name` for messages), for the exporter plugin.
std::string encode_color_octree(const std::string& name, double leaf, const std::vector<Index3>& voxels,
                                const std::vector<std::array<uint8_t, 3>>& colours);

// An OcTree .bt of the voxels: the bytes liboctomap's writeBinary writes
// (maximum likelihood, pruned, so 8 occupied siblings become one larger
// leaf), except that the resolution keeps all 17 digits.
void write_binary_octree(const std::string& path, double leaf, const std::vector<Index3>& voxels);

}  // namespace graspmap::io
