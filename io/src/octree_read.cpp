#include "graspmap/io/octree_read.hpp"
#include "graspmap/io/voxel_set_sink.hpp"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <istream>
#include <memory>
#include <new>
#include <sstream>
#include <stdexcept>
#include <streambuf>

#include "graspmap/core/memory_budget.hpp"

namespace graspmap::io {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what, const std::string& todo) {
  throw std::runtime_error("cannot read octree '" + path + "': " + what + "; " + todo);
}

// An istream over the validated bytes, so liboctomap reads exactly what was
// checked (the file could change between two opens). readBinary calls tellg,
// hence the seek overrides.
class MemoryBuf : public std::streambuf {
 public:
  MemoryBuf(const char* data, std::size_t size) {
    char* p = const_cast<char*>(data);  // get area only: never written
    setg(p, p, p + size);
  }

 protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
    off_type base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? gptr() - eback()
                                                                               : egptr() - eback();
    off_type to = base + off;
    if (to < 0 || to > egptr() - eback()) return pos_type(off_type(-1));
    setg(eback(), eback() + to, egptr());
    return pos_type(to);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode m) override {
    return seekoff(off_type(pos), std::ios_base::beg, m);
  }
};

// Debian's liboctomap is built without NDEBUG and prints "Reading binary
// octree type ..." to std::cerr on every read; hold its chatter while it
// runs and quote it only when it refuses the file.
class CerrCapture {
 public:
  CerrCapture() : old_(std::cerr.rdbuf(text_.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(old_); }
  std::string last_line() const {
    std::string t = text_.str();
    while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
    std::string::size_type nl = t.rfind('\n');
    return nl == std::string::npos ? t : t.substr(nl + 1);
  }

 private:
  std::ostringstream text_;
  std::streambuf* old_;
};

std::string read_all(const std::string& path) {
  struct stat sb;
  if (::stat(path.c_str(), &sb) != 0)
    fail(path, std::strerror(errno), "check the path");
  if (!S_ISREG(sb.st_mode)) fail(path, "not a regular file", "give a .bt or .ot file");
  require_memory(uint64_t(sb.st_size), "reading octree '" + path + "'");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::strerror(errno), "check that the file is readable");
  std::string bytes(std::size_t(sb.st_size), '\0');
  in.read(&bytes[0], std::streamsize(bytes.size()));
  if (std::size_t(in.gcount()) != bytes.size() || in.peek() != std::char_traits<char>::eof())
    fail(path, "the file changed size while it was read", "read it again once it is complete");
  return bytes;
}

template <class Tree>
void emit_leaves(const Tree& tree, const std::string& path, const gm_voxel_sink& sink,
                 OctreeReadResult& r) {
  const unsigned depth_max = tree.getTreeDepth();  // 16 in every liboctomap build
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey key = it.getIndexKey();  // the leaf's lowest corner
    const uint32_t edge = uint32_t(1) << (depth_max - it.getDepth());
    const int32_t min[3] = {int32_t(key[0]) - 32768, int32_t(key[1]) - 32768,
                            int32_t(key[2]) - 32768};
    const uint32_t size[3] = {edge, edge, edge};
    if (sink.add_box(sink.host, min, size) != GM_OK)
      fail(path, "the host refused a voxel box", "see the host's message");
    ++r.occupied_leaves;
    r.occupied_voxels += uint64_t(edge) * edge * edge;
  }
}

[[noreturn]] void refused(const std::string& path, const CerrCapture& chatter) {
  std::string said = chatter.last_line();
  fail(path, "liboctomap refused the file" + (said.empty() ? std::string() : " (" + said + ")"),
       "re-export it from OctoMap");
}

// The library's own readers, on bytes validate_octree_bytes accepted.
std::unique_ptr<octomap::AbstractOcTree> load(std::istream& in, const OctreeHeader& h,
                                              const std::string& path) {
  CerrCapture chatter;
  if (h.format == OctreeFormat::Binary) {
    std::unique_ptr<octomap::OcTree> tree(new octomap::OcTree(h.resolution));
    if (!tree->readBinary(in)) refused(path, chatter);
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(in));
  if (!tree) refused(path, chatter);
  return tree;
}

}  // namespace

OctreeReadResult read_octree_file(const std::string& path, const gm_voxel_sink& sink) {
  const std::string bytes = read_all(path);
  OctreeHeader h;
  const OctreeStreamStats st = validate_octree_bytes(bytes, path, &h);
  require_memory(octree_memory_estimate(st.nodes, st.inner_nodes),
                 "loading octree '" + path + "' (" + std::to_string(st.nodes) + " nodes)");

  OctreeReadResult r;
  r.format = h.format;
  r.id = h.id;
  r.nodes = st.nodes;
  r.resolution = h.resolution;
  std::unique_ptr<octomap::AbstractOcTree> tree;
  // A tree without nodes is never handed over: for an .ot, readData would
  // create a root and read it past the end of the stream.
  if (h.size > 0) {
    MemoryBuf buf(bytes.data(), bytes.size());
    std::istream in(&buf);
    try {
      tree = load(in, h, path);
    } catch (const std::bad_alloc&) {
      fail(path, "out of memory while loading " + std::to_string(st.nodes) + " nodes",
           "use a machine with more memory or a smaller map");
    }
    r.resolution = tree->getResolution();
    if (tree->size() != st.nodes)
      fail(path, "liboctomap read " + std::to_string(tree->size()) + " nodes, not " +
                     std::to_string(st.nodes), "report this file as a graspmap bug");
  }
  if (sink.set_resolution(sink.host, r.resolution) != GM_OK)
    fail(path, "the host refused its resolution", "see the host's message");
  if (auto* c = dynamic_cast<octomap::ColorOcTree*>(tree.get()))
    emit_leaves(*c, path, sink, r);
  else if (auto* o = dynamic_cast<octomap::OcTree*>(tree.get()))
    emit_leaves(*o, path, sink, r);
  else if (tree)
    fail(path, "liboctomap made an unexpected tree type '" + tree->getTreeType() + "'",
         "give an OcTree or ColorOcTree file");
  if (sink.set_info) {
    sink.set_info(sink.host, "format", h.format == OctreeFormat::Binary ? "bt" : "ot");
    sink.set_info(sink.host, "octree_type", h.id.c_str());
    sink.set_info(sink.host, "octree_nodes", std::to_string(st.nodes).c_str());
  }
  return r;
}

VoxelSet read_octree_file(const std::string& path, OctreeReadResult* result) {
  VoxelSet set;
  OctreeReadResult r = read_octree_file(path, voxel_set_sink(set));
  if (result) *result = r;
  return set;
}

}  // namespace graspmap::io
