// Reader plugin for triangle meshes (OBJ, STL, PLY, OFF, glTF/GLB) through
// assimp, voxelised with graspmap::io::voxelize_mesh (exact shell +
// generalised winding number). Options: leaf=METRES | voxels=N, units=,
// scale=, transform=, fill=0|1, min_region_winding=W, labels=PATH (a CSV of the shell voxels' OBJ material
// names). See docs/readers.md. No C++ exception crosses the ABI.
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

#include "graspmap/core/memory_budget.hpp"
#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/mesh.hpp"
#include "reader_common.hpp"

namespace {

using namespace graspmap;
using namespace graspmap::io;



int read_mesh(const char* source, const gm_option* options, size_t option_count, const gm_voxel_sink* sink,
              char* err, size_t err_len) {
  return graspmap::readers::guarded_read("mesh", source, sink, err, err_len, [&] {
    GeometryOptions geo;
    VoxelizeOptions vo;
    std::string labels_path;
    for (size_t o = 0; o < option_count; ++o) {
      std::string key = options[o].key ? options[o].key : "", value = options[o].value ? options[o].value : "";
      if (take_geometry_option(geo, key, value, "mesh")) continue;
      if (key == "fill") {
        if (value != "0" && value != "1") throw std::runtime_error("reader 'mesh': fill=" + value + " must be 0 or 1");
        vo.fill = value == "1";
      } else if (key == "min_region_winding") {
        double m = parse_number(key, value);
        if (!(m >= 0 && m <= 1))
          throw std::runtime_error("reader 'mesh': min_region_winding=" + value + " must be in [0, 1]");
        vo.min_region_winding = m;
      } else if (key == "labels") {
        labels_path = value;
      } else {
        throw std::runtime_error("reader 'mesh': unknown option '" + key +
                                 "' (accepted: leaf, voxels, units, scale, transform, fill, min_region_winding, labels)");
      }
    }
    TriMesh mesh = load_mesh(source, geo);
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    vo.leaf = resolve_leaf(geo, lo, hi, "mesh");
    vo.what = std::string("mesh '") + source + "'";
    // Named materials travel with their shell voxels to the host (add_label)
    // and so into map.ply and grasps.json; labels=PATH also writes them as CSV.
    bool named = false;
    for (const std::string& n : mesh.material_names) named |= !n.empty();
    const bool to_host = named && sink->add_label;
    vo.want_labels = !labels_path.empty() || to_host;
    check_index_range(lo, hi, vo.leaf, vo.what);
    readers::send_resolution(sink, vo.leaf, "mesh", num(vo.leaf));
    std::vector<VoxelLabel> labels;
    VoxelizeStats st = voxelize_mesh(
        mesh, vo, [&](const Index3& m, uint32_t len) { readers::send_run(sink, m, len, "mesh"); }, &labels);
    if (to_host)
      for (const VoxelLabel& l : labels) {
        const std::string& name = mesh.material_names[l.material];
        if (name.empty()) continue;
        const int32_t ijk[3] = {l.voxel.i, l.voxel.j, l.voxel.k};
        if (sink->add_label(sink->host, ijk, name.c_str()) != GM_OK)
          throw std::runtime_error("reader 'mesh': the host refused a voxel label");
      }
    if (!labels_path.empty()) {
      std::string csv = "i,j,k,material\n";
      for (const VoxelLabel& l : labels)
        csv += std::to_string(l.voxel.i) + "," + std::to_string(l.voxel.j) + "," + std::to_string(l.voxel.k) + "," +
               mesh.material_names[l.material] + "\n";
      write_file_atomically(labels_path, csv);
    }
    if (sink->set_info) {
      auto info = [&](const char* k, const std::string& v) { sink->set_info(sink->host, k, v.c_str()); };
      info("format", mesh.format);
      info("triangles", std::to_string(st.triangles));
      info("degenerate_triangles", std::to_string(st.degenerate));
      info("shell_voxels", std::to_string(st.shell));
      info("inside_voxels", std::to_string(st.inside));
      if (vo.fill) {
        info("enclosed_pockets_filled", std::to_string(st.pocket_voxels) + " voxels (counted in inside_voxels)");
        info("open_regions_dropped", std::to_string(st.open_regions) + " regions, " + std::to_string(st.open_voxels) +
                                         " voxels (|w| > " + num(vo.winding_threshold) + " but below " +
                                         num(vo.min_region_winding) +
                                         " on average over the region: the cavity of a bowl, dish or open box)");
        info("flipped_triangles", std::to_string(st.flipped_triangles) +
                                      " (turned to agree with their neighbours and face out, for the winding number)");
        info("winding_queries", std::to_string(st.winding_queries) + " (" + std::to_string(st.refined_components) +
                                    " components judged voxel by voxel)");
      }
      char tbuf[160];
      std::snprintf(tbuf, sizeof tbuf, "%.3f s (shell %.3f, winding number %.3f, regions %.3f)", st.seconds,
                    st.seconds_shell, st.seconds_winding, st.seconds_regions);
      info("voxelize_seconds", tbuf);
      info("voxelize_grid", std::to_string(st.nx) + " x " + std::to_string(st.ny) + " x " + std::to_string(st.nz) + ", " +
                                std::to_string(st.bricks) + " bricks of 64x8x8, " + std::to_string(st.surface_bricks) +
                                " on the surface; " + format_bytes(st.work_bytes) + " estimated");
      info("voxelizer", vo.fill ? "shell (triangle-box overlap) + generalised winding number |w| > " +
                                      num(vo.winding_threshold) + ", open regions dropped, enclosed pockets filled"
                                : "shell only");
      std::string mats;
      for (const std::string& n : mesh.material_names)
        if (!n.empty()) mats += (mats.empty() ? "" : ",") + n;
      if (!mats.empty()) info("materials", mats);
      if (geo.units != 1) info("units", geo.units_name);
      if (geo.scale != 1) info("scale", num(geo.scale));
    }
  });
}

}  // namespace

GM_DEFINE_READER("mesh", GRASPMAP_VERSION, "obj,stl,ply,off,gltf,glb", "",
                 "triangle meshes (obj, stl, ply, off, gltf, glb) via assimp, voxelised: shell + "
                 "winding number; options leaf|voxels, units, scale, transform, fill, min_region_winding, labels",
                 &read_mesh)
