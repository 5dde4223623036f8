// Exporter: map.ot (outputs.md), an OctoMap ColorOcTree coloured by score.
#include "exporter_common.hpp"
#include "graspmap/io/colormap.hpp"
#include "graspmap/io/octree_write.hpp"

namespace {
int export_ot(const gm_run_view* v, const gm_output_sink* out, char* err, size_t err_len) {
  return graspmap::exporters::guarded("ot exporter", err, err_len, [&] {
    graspmap::exporters::check_view(v);
    std::vector<graspmap::Index3> voxels;
    std::vector<std::array<uint8_t, 3>> colours;
    voxels.reserve(v->voxel_count);
    colours.reserve(v->voxel_count);
    for (size_t i = 0; i < v->voxel_count; ++i) {
      voxels.push_back({v->voxels[3 * i], v->voxels[3 * i + 1], v->voxels[3 * i + 2]});
      colours.push_back(graspmap::io::viridis(v->value[i]));
    }
    graspmap::exporters::write_output(out, "map.ot",
                                      graspmap::io::encode_color_octree("map.ot", v->leaf, voxels, colours));
  });
}
}  // namespace

GM_DEFINE_EXPORTER("export-ot", "ot", "map.ot", "the map as an OctoMap ColorOcTree for octovis, viridis by score",
                   export_ot)
