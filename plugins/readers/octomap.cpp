// Reader plugin for OctoMap .bt and .ot files: a thin C wrapper over
// graspmap::io::read_octree_file, which validates the bytes before the real
// liboctomap reads them. No C++ exception crosses the ABI.
#include "graspmap/io/octree_read.hpp"
#include "reader_common.hpp"

namespace {

int read_octomap(const char* source, const gm_option* options, size_t option_count,
                 const gm_voxel_sink* sink, char* err, size_t err_len) {
  return graspmap::readers::guarded_read("octomap", source, sink, err, err_len, [&] {
    graspmap::readers::refuse_options("octomap", options, option_count,
                                      "an octree's leaf size is its resolution, fixed by the file");
    graspmap::io::read_octree_file(source, *sink);
  });
}

}  // namespace

GM_DEFINE_READER("octomap", GRASPMAP_VERSION, "bt,ot", "",
                 "OctoMap OcTree files: .bt (binary) and .ot (OcTree, ColorOcTree), read with liboctomap after "
                 "validation",
                 &read_octomap)
