// Loading an OctoMap .bt / .ot file as boxes of whole voxels.
//
// The bytes are validated first (octree_stream.hpp), then read by the real
// liboctomap (OcTree::readBinary, AbstractOcTree::read), so occupancy is the
// library's own isNodeOccupied at its default threshold. Every occupied
// leaf becomes one cube: min index = leaf key - 32768 (spec section 1, never
// through float coordinates), edge 2^(16 - depth).
#pragma once

#include <cstdint>
#include <string>

#include "graspmap/io/octree_stream.hpp"
#include "graspmap/plugin_abi.h"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::io {

struct OctreeReadResult {
  OctreeFormat format = OctreeFormat::Binary;
  std::string id;               // tree type from the header
  double resolution = 0;        // the tree's leaf size
  uint64_t nodes = 0;           // liboctomap's size()
  uint64_t occupied_leaves = 0; // cubes emitted
  uint64_t occupied_voxels = 0; // finest-level voxels they cover
};

// Calls sink.set_resolution once, then sink.add_box per occupied leaf, and
// sink.set_info for "format" (bt|ot), "octree_type", "octree_nodes". The
// tree is freed before returning. Throws std::runtime_error naming `path`
// (unreadable, corrupt, too large for memory, or refused by the sink).
// While liboctomap parses, std::cerr is redirected to hold the library's
// debug chatter: do not write to std::cerr from other threads meanwhile.
OctreeReadResult read_octree_file(const std::string& path, const gm_voxel_sink& sink);

// The same into a VoxelSet (leaf, one box per occupied leaf, info).
VoxelSet read_octree_file(const std::string& path, OctreeReadResult* result = nullptr);

}  // namespace graspmap::io
