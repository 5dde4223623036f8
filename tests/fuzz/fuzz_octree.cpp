// .bt (GRASPMAP_FUZZ_OT=0) and .ot (=1) files: the validator, then the
// reader path (liboctomap on the validated bytes, leaves to boxes).
//
// The input is the file after its first line (the magic line is prepended,
// so mutations are spent on the header fields and the node stream); an input
// that starts with '#' is taken whole, so seeds may also be complete files.
// Invariants: the validator either refuses with std::runtime_error or
// accepts, and bytes it accepts are read by liboctomap into a tree of the
// node count it stated (octree_stream.hpp's promise).
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "graspmap/io/octree_read.hpp"
#include "graspmap/io/octree_stream.hpp"

using namespace graspmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static fuzz::ScratchFile scratch(GRASPMAP_FUZZ_OT ? ".ot" : ".bt");
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (bytes.empty() || bytes[0] != '#')
    bytes = (GRASPMAP_FUZZ_OT ? "# Octomap OcTree file\n" : "# Octomap OcTree binary file\n") + bytes;
  io::OctreeHeader h;
  io::OctreeStreamStats st;
  try {
    st = io::validate_octree_bytes(bytes, "fuzz", &h);
  } catch (const std::exception&) {
    return 0;  // refused, as it should be: one message, no crash
  }
  if (h.resolution <= 0 || h.data_offset > bytes.size() || st.nodes != h.size || st.data_end != bytes.size())
    fuzz::broken("the validator accepted a stream whose stats disagree with its header");
  io::OctreeReadResult r;
  try {
    io::read_octree_file(scratch.write(bytes), &r);
  } catch (const std::exception& e) {
    const std::string what = e.what();
    // An empty tree or one without occupied leaves is refused by the reader
    // on purpose; anything else means liboctomap disagrees with the validator.
    if (what.find("liboctomap refused") != std::string::npos) fuzz::broken("validator accepted, liboctomap refused: " + what);
    return 0;
  }
  if (r.nodes != st.nodes) fuzz::broken("liboctomap read a different node count than the validator walked");
  return 0;
}
