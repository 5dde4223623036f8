#include "graspmap/io/octree_write.hpp"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdlib>
#include <locale>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "graspmap/core/memory_budget.hpp"
#include "graspmap/io/atomic_file.hpp"

namespace graspmap::io {
namespace {

void check_leaf(const std::string& path, double leaf) {
  if (!std::isnormal(leaf) || !(leaf > 0))
    throw std::runtime_error("cannot write octree '" + path + "': the leaf size " +
                             std::to_string(leaf) + " is not a finite number > 0 (internal error)");
}

octomap::OcTreeKey key_of(const std::string& path, const Index3& v) {
  const int32_t c[3] = {v.i, v.j, v.k};
  for (int32_t x : c)
    if (x < -32768 || x > 32767)
      throw std::runtime_error("cannot write octree '" + path + "': voxel (" + std::to_string(v.i) +
                               ", " + std::to_string(v.j) + ", " + std::to_string(v.k) +
                               ") is outside OctoMap's index range [-32768, 32767]; use a coarser "
                               "leaf size or move the target nearer the origin");
  return octomap::OcTreeKey(uint16_t(v.i + 32768), uint16_t(v.j + 32768), uint16_t(v.k + 32768));
}

// Nodes of a tree of n leaves: at most 16 inner nodes above each, far fewer
// when they share parents; estimate 2 per leaf plus one path.
void check_memory(const std::string& path, std::size_t n) {
  require_memory(uint64_t(n) * 2u * 112u + 17u * 112u, "writing octree '" + path + "'");
}

// liboctomap writes the header's resolution with the stream's precision, 6
// digits by default, which loses most leaf sizes: use the fewest digits that
// read back to the same double (0.1 stays "0.1").
void prepare(std::ostream& s, double leaf) {
  int p = 6;
  for (; p < std::numeric_limits<double>::max_digits10; ++p) {
    std::ostringstream o;
    o.imbue(std::locale::classic());
    o.precision(p);
    o << leaf;
    if (std::strtod(o.str().c_str(), nullptr) == leaf) break;
  }
  s.precision(p);
}

// OccupancyOcTreeBase::writeBinaryNode, byte for byte: per node 2 bits per
// child (bit 2i, 2i+1 of byte i/4: 11 inner, 01 occupied, 10 free, 00
// absent), then the inner children depth first. Written here because
// Debian's liboctomap, built without NDEBUG, prints to stderr on every
// writeBinary and that cannot be held back.
void write_binary_node(std::ostream& s, const octomap::OcTree& t, const octomap::OcTreeNode* node) {
  char bytes[2] = {0, 0};
  for (unsigned i = 0; i < 8; ++i) {
    if (!t.nodeChildExists(node, i)) continue;
    const octomap::OcTreeNode* c = t.getNodeChild(node, i);
    const unsigned code = t.nodeHasChildren(c) ? 3u : t.isNodeOccupied(c) ? 2u : 1u;
    bytes[i / 4] = char(bytes[i / 4] | (code << (2 * (i % 4))));
  }
  s.write(bytes, 2);
  for (unsigned i = 0; i < 8; ++i)
    if (t.nodeChildExists(node, i) && t.nodeHasChildren(t.getNodeChild(node, i)))
      write_binary_node(s, t, t.getNodeChild(node, i));
}

}  // namespace

std::string encode_color_octree(const std::string& path, double leaf, const std::vector<Index3>& voxels,
                                const std::vector<std::array<uint8_t, 3>>& colours) {
  check_leaf(path, leaf);
  if (colours.size() != voxels.size())
    throw std::runtime_error("cannot write octree '" + path + "': " + std::to_string(voxels.size()) +
                             " voxels but " + std::to_string(colours.size()) + " colours (internal error)");
  check_memory(path, voxels.size());
  octomap::ColorOcTree tree(leaf);
  for (std::size_t n = 0; n < voxels.size(); ++n) {
    octomap::ColorOcTreeNode* node = tree.updateNode(key_of(path, voxels[n]), true, true);
    node->setColor(colours[n][0], colours[n][1], colours[n][2]);
  }
  if (voxels.empty()) tree.updateNode(key_of(path, Index3{}), false, true);
  tree.updateInnerOccupancy();
  std::ostringstream o;
  prepare(o, leaf);
  tree.write(o);
  if (!o) throw std::runtime_error("cannot encode octree '" + path + "' (internal error)");
  return o.str();
}

void write_color_octree(const std::string& path, double leaf, const std::vector<Index3>& voxels,
                        const std::vector<std::array<uint8_t, 3>>& colours) {
  write_file_atomically(path, encode_color_octree(path, leaf, voxels, colours));
}

void write_binary_octree(const std::string& path, double leaf, const std::vector<Index3>& voxels) {
  check_leaf(path, leaf);
  check_memory(path, voxels.size());
  octomap::OcTree tree(leaf);
  for (const Index3& v : voxels) tree.updateNode(key_of(path, v), true, true);
  tree.updateInnerOccupancy();
  // What AbstractOccupancyOcTree::writeBinary does: maximum likelihood,
  // prune, then writeBinaryConst's header and node stream.
  tree.toMaxLikelihood();
  tree.prune();
  AtomicFile f(path);
  std::ostream& s = f.stream();
  prepare(s, leaf);
  s << "# Octomap OcTree binary file\n# (feel free to add / change comments, but leave the first "
       "line as it is!)\n#\n"
    << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\nres " << tree.getResolution()
    << "\ndata\n";
  if (tree.getRoot()) write_binary_node(s, tree, tree.getRoot());
  f.commit();
}

}  // namespace graspmap::io
