// Exporter: grasps.csv, the best grasps one per row for spreadsheets and
// pandas. Same numbers as grasps.json, shortest round-trip form.
#include "exporter_common.hpp"

namespace {
int export_csv(const gm_run_view* v, const gm_output_sink* out, char* err, size_t err_len) {
  using graspmap::exporters::exact;
  return graspmap::exporters::guarded("csv exporter", err, err_len, [&] {
    graspmap::exporters::check_view(v);
    const uint32_t computed = graspmap::exporters::terms_computed(v);
    std::string s =
        "rank,score,voxel_i,voxel_j,voxel_k,x,y,z,approach_x,approach_y,approach_z,closing_x,closing_y,closing_z,"
        "binormal_x,binormal_y,binormal_z,qw,qx,qy,qz,roll_index,roll_deg,region_total,region_occupied,"
        "collisions,rays,hits,hits_left,hits_right,hits_with_normal";
    // --depths: each grasp's own standoff, as a last column.
    const bool depths = graspmap::exporters::has_depths(v);
    s += depths ? ",standoff\n" : "\n";
    for (size_t i = 0; i < v->grasp_count; ++i) {
      const gm_grasp_view& g = v->grasps[i];
      s += std::to_string(g.rank) + "," + exact(g.score);
      for (int a = 0; a < 3; ++a) s += "," + std::to_string(g.voxel[a]);
      for (const double* a : {g.position, g.approach, g.closing, g.binormal})
        for (int c = 0; c < 3; ++c) s += "," + exact(a[c]);
      for (int q = 0; q < 4; ++q) s += "," + exact(g.quaternion_wxyz[q]);
      s += "," + std::to_string(g.roll_index) + "," + exact(g.roll_deg);
      // A term the run did not compute is an empty field, never 0.
      for (const graspmap::TermField& t : graspmap::term_fields(graspmap::exporters::terms_of_view(g)))
        s += "," + (computed & t.bit ? std::to_string(t.value) : std::string());
      if (depths) s += "," + exact(v->grasp_standoff[i]);
      s += "\n";
    }
    graspmap::exporters::write_output(out, "grasps.csv", s);
  });
}
}  // namespace

GM_DEFINE_EXPORTER("export-csv", "csv", "grasps.csv", "the best grasps as CSV, one row per grasp", export_csv)
