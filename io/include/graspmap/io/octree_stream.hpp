// Validation of OctoMap .bt and .ot bytes before liboctomap sees them.
//
// liboctomap trusts its input: it recurses as deep as the bits say, reads
// past the end of the stream, and for an .ot never checks the node count.
// These functions parse the header exactly as AbstractOcTree::readHeader
// does (whitespace-separated tokens), only stricter, and walk the node
// stream the way OccupancyOcTreeBase::readBinaryNode (.bt) and
// OcTreeBaseImpl::readNodesRecurs (.ot) would, without allocating. Bytes
// they accept are read by liboctomap into the tree they describe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace graspmap::io {

enum class OctreeFormat { Binary, Full };  // .bt (2 bits per child), .ot (full node data)

struct OctreeHeader {
  OctreeFormat format = OctreeFormat::Binary;
  std::string id;           // "OcTree", "ColorOcTree", ...
  uint64_t size = 0;        // node count the header claims
  double resolution = 0;    // leaf edge, metres
  std::size_t data_offset = 0;  // first byte of the node stream
};

struct OctreeStreamStats {
  uint64_t nodes = 0;        // every node, root included (liboctomap's size())
  uint64_t inner_nodes = 0;  // nodes with children
  std::size_t data_end = 0;  // one past the last byte of the node stream
};

// Throws std::runtime_error("<name>: <what>; <what to do>") for anything
// that is not a well-formed header; `name` is the file name used in messages.
OctreeHeader parse_octree_header(const std::string& bytes, const std::string& name);

// Parses the header and walks the whole node stream: depth at most 16, no
// read past the end, node count equal to the header's, no trailing bytes,
// finite log-odds (.ot). Throws std::runtime_error naming `name`.
OctreeStreamStats validate_octree_bytes(const std::string& bytes, const std::string& name,
                                        OctreeHeader* header_out = nullptr);

// Bytes liboctomap allocates for a tree of `nodes` nodes of which `inner`
// have children (node object plus 8-pointer child array, with malloc
// overhead); used to refuse a load before it starts.
uint64_t octree_memory_estimate(uint64_t nodes, uint64_t inner);

}  // namespace graspmap::io
