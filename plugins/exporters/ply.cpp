// Exporter: map.ply (outputs.md), one vertex per mapped surface voxel.
#include "exporter_common.hpp"

namespace {
int export_ply(const gm_run_view* v, const gm_output_sink* out, char* err, size_t err_len) {
  return graspmap::exporters::guarded("ply exporter", err, err_len, [&] {
    graspmap::exporters::check_view(v);
    graspmap::io::write_map_ply(graspmap::exporters::map_view_of(v), graspmap::exporters::open_output(out, "map.ply"));
  });
}
}  // namespace

GM_DEFINE_EXPORTER("export-ply", "ply", "map.ply",
                   "the map as binary PLY: centre, normal, score, best roll, per-roll scores, viridis colour",
                   export_ply)
