// Exporter: grasps.json (outputs.md), the best grasps with frames and terms.
#include "exporter_common.hpp"

namespace {
int export_json(const gm_run_view* v, const gm_output_sink* out, char* err, size_t err_len) {
  return graspmap::exporters::guarded("json exporter", err, err_len, [&] {
    graspmap::exporters::check_view(v);
    graspmap::exporters::write_output(out, "grasps.json",
                                      graspmap::io::encode_grasps_json(graspmap::exporters::document_of(v)));
  });
}
}  // namespace

GM_DEFINE_EXPORTER("export-json", "json", "grasps.json",
                   "the best grasps with poses, quaternions, probe terms and the run's settings", export_json)
