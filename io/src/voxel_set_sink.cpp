#include "graspmap/io/voxel_set_sink.hpp"

namespace graspmap::io {

gm_voxel_sink voxel_set_sink(VoxelSet& set) {
  gm_voxel_sink sink{};
  sink.host = &set;
  sink.set_resolution = [](void* host, double leaf) {
    static_cast<VoxelSet*>(host)->leaf = leaf;
    return int(GM_OK);
  };
  sink.add_box = [](void* host, const int32_t min[3], const uint32_t size[3]) {
    VoxelBox b;
    b.min = {min[0], min[1], min[2]};
    for (int a = 0; a < 3; ++a) b.size[a] = size[a];
    static_cast<VoxelSet*>(host)->boxes.push_back(b);
    return int(GM_OK);
  };
  sink.set_info = [](void* host, const char* key, const char* value) {
    static_cast<VoxelSet*>(host)->info[key] = value;
  };
  return sink;
}

}  // namespace graspmap::io
