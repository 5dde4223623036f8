// Reader plugin for triangle meshes (OBJ, STL, PLY, OFF, glTF/GLB) through
// assimp, voxelised with graspmap::io::voxelize_mesh (exact shell + Embree
// 6-ray parity vote). Options: leaf=METRES | voxels=N, units=, scale=,
// transform=, fill=0|1, labels=PATH (a CSV of the shell voxels' OBJ material
// names). See docs/readers.md. No C++ exception crosses the ABI.
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/mesh.hpp"
#include "graspmap/plugin_abi.h"

#ifndef GRASPMAP_VERSION
#define GRASPMAP_VERSION "unknown"
#endif

namespace {

using namespace graspmap;
using namespace graspmap::io;

int report(char* err, size_t err_len, const std::string& message) {
  if (err && err_len > 0) std::snprintf(err, err_len, "%s", message.c_str());
  return GM_ERROR;
}

struct SinkError {
  std::string what;
};

int read_mesh(const char* source, const gm_option* options, size_t option_count, const gm_voxel_sink* sink,
              char* err, size_t err_len) {
  try {
    if (!source || !sink || !sink->set_resolution || !sink->add_box)
      return report(err, err_len, "reader 'mesh': called without a source or a complete sink (host error)");
    GeometryOptions geo;
    VoxelizeOptions vo;
    std::string labels_path;
    for (size_t o = 0; o < option_count; ++o) {
      std::string key = options[o].key ? options[o].key : "", value = options[o].value ? options[o].value : "";
      if (take_geometry_option(geo, key, value, "mesh")) continue;
      if (key == "fill") {
        if (value != "0" && value != "1") return report(err, err_len, "reader 'mesh': fill=" + value + " must be 0 or 1");
        vo.fill = value == "1";
      } else if (key == "max_sky") {
        double m = parse_number(key, value);
        if (!(m >= 0 && m <= 26)) return report(err, err_len, "reader 'mesh': max_sky=" + value + " must be in [0, 26]");
        vo.max_sky = m;
      } else if (key == "labels") {
        labels_path = value;
      } else {
        return report(err, err_len, "reader 'mesh': unknown option '" + key +
                                        "' (accepted: leaf, voxels, units, scale, transform, fill, max_sky, labels)");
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
    if (sink->set_resolution(sink->host, vo.leaf) != GM_OK)
      return report(err, err_len, "reader 'mesh': the host refused the leaf size " + num(vo.leaf) + " m");
    std::vector<VoxelLabel> labels;
    VoxelizeStats st = voxelize_mesh(
        mesh, vo,
        [&](const Index3& m, uint32_t len) {
          const int32_t mn[3] = {m.i, m.j, m.k};
          const uint32_t size[3] = {len, 1, 1};
          if (sink->add_box(sink->host, mn, size) != GM_OK) throw SinkError{"reader 'mesh': the host refused a voxel run"};
        },
        &labels);
    if (to_host)
      for (const VoxelLabel& l : labels) {
        const std::string& name = mesh.material_names[l.material];
        if (name.empty()) continue;
        const int32_t ijk[3] = {l.voxel.i, l.voxel.j, l.voxel.k};
        if (sink->add_label(sink->host, ijk, name.c_str()) != GM_OK)
          return report(err, err_len, "reader 'mesh': the host refused a voxel label");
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
      info("enclosed_pockets_filled", std::to_string(st.pocket_voxels) + " voxels (counted in inside_voxels)");
      info("open_regions_dropped", std::to_string(st.open_regions) + " regions, " + std::to_string(st.open_voxels) +
                                       " voxels (voted inside but seeing open sky in > " + num(vo.max_sky) +
                                       " of 26 directions on average: the concave side of a bowl or dish)");
      char tbuf[160];
      std::snprintf(tbuf, sizeof tbuf, "%.3f s (shell %.3f, parity rays %.3f, vote %.3f, enclosure %.3f)", st.seconds,
                    st.seconds_shell, st.seconds_rays, st.seconds_vote, st.seconds_enclosure);
      info("voxelize_seconds", tbuf);
      info("voxelize_grid", std::to_string(st.nx) + " x " + std::to_string(st.ny) + " x " + std::to_string(st.nz));
      info("voxelizer", vo.fill ? "shell (triangle-box overlap) + 6-ray parity vote >= 4 (Embree), enclosed regions only"
                                : "shell only");
      std::string mats;
      for (const std::string& n : mesh.material_names)
        if (!n.empty()) mats += (mats.empty() ? "" : ",") + n;
      if (!mats.empty()) info("materials", mats);
      if (geo.units != 1) info("units", geo.units_name);
      if (geo.scale != 1) info("scale", num(geo.scale));
    }
    return GM_OK;
  } catch (const SinkError& e) {
    return report(err, err_len, e.what);
  } catch (const std::bad_alloc&) {
    return report(err, err_len, std::string("reader 'mesh': out of memory voxelising '") + source + "'; use a coarser leaf");
  } catch (const std::exception& e) {
    return report(err, err_len, e.what());
  } catch (...) {
    return report(err, err_len, std::string("reader 'mesh': unknown error reading '") + source + "'");
  }
}

const gm_reader_api kApi = {sizeof(gm_reader_api), "obj,stl,ply,off,gltf,glb", "", &read_mesh};

const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_READER, "mesh", GRASPMAP_VERSION,
                              "triangle meshes (obj, stl, ply, off, gltf, glb) via assimp, voxelised: shell + "
                              "6-ray parity vote; options leaf|voxels, units, scale, transform, fill, labels",
                              &kApi};

}  // namespace

extern "C" GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
