// Reader plugin for point clouds (PCD ascii/binary/binary_compressed, PLY)
// through PCL, with the thesis's preprocessing (graspmap/io/cloud.hpp):
// NaN removal, range crop, box of interest, statistical outlier removal
// (k = 30, alpha = 1), optional ICP registration of several views, voxel
// occupancy with cells in double. Several views come as one source joined by
// ';' ("a.pcd;b.pcd"). See docs/readers.md.
#include <cstdio>
#include <exception>
#include <string>

#include "graspmap/io/cloud.hpp"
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

int read_cloud(const char* source, const gm_option* options, size_t option_count, const gm_voxel_sink* sink,
               char* err, size_t err_len) {
  try {
    if (!source || !sink || !sink->set_resolution || !sink->add_box)
      return report(err, err_len, "reader 'cloud': called without a source or a complete sink (host error)");
    CloudOptions co;
    for (size_t o = 0; o < option_count; ++o) {
      std::string key = options[o].key ? options[o].key : "", value = options[o].value ? options[o].value : "";
      if (!take_cloud_option(co, key, value))
        return report(err, err_len, "reader 'cloud': unknown option '" + key +
                                        "' (accepted: leaf, voxels, units, scale, transform, range, roi, sor_k, "
                                        "sor_alpha, register, icp_distance, icp_iterations)");
    }
    std::vector<std::string> paths = split_sources(source);
    CloudResult cr = load_clouds(paths, co);
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (const Vec3& p : cr.points)
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)},
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    double h = resolve_leaf(co.geo, lo, hi, "cloud");
    check_index_range(lo, hi, h, std::string("cloud '") + source + "'");
    if (sink->set_resolution(sink->host, h) != GM_OK)
      return report(err, err_len, "reader 'cloud': the host refused the leaf size " + num(h) + " m");
    uint64_t voxels = voxelize_points(cr.points, h, [&](const Index3& m, uint32_t len) {
      const int32_t mn[3] = {m.i, m.j, m.k};
      const uint32_t size[3] = {len, 1, 1};
      if (sink->add_box(sink->host, mn, size) != GM_OK) throw SinkError{"reader 'cloud': the host refused a voxel run"};
    });
    if (sink->set_info) {
      uint64_t pts = 0, kept = 0, dropped = 0;
      std::string per_view;
      for (const CloudViewStats& v : cr.views) {
        pts += v.points, kept += v.kept, dropped += v.dropped_outliers;
        per_view += (per_view.empty() ? "" : "; ") + v.path + ": " + std::to_string(v.points) + " points, " +
                    std::to_string(v.finite) + " finite, " + std::to_string(v.in_range) + " in range, " +
                    std::to_string(v.in_roi) + " in roi, " + std::to_string(v.dropped_outliers) + " outliers dropped, " +
                    std::to_string(v.kept) + " kept" +
                    (v.registered ? ", icp fitness " + num(v.icp_fitness) + " m^2" : "");
      }
      auto info = [&](const char* k, const std::string& v) { sink->set_info(sink->host, k, v.c_str()); };
      info("cloud_points", std::to_string(pts));
      info("cloud_kept", std::to_string(kept));
      info("cloud_outliers_dropped", std::to_string(dropped));
      info("cloud_voxels", std::to_string(voxels));
      info("cloud_views", per_view);
      info("cloud_preprocessing", "nan removal, range " + num(co.range_min) + ".." + num(co.range_max) + " m" +
                                      (co.has_roi ? ", roi box" : "") + ", statistical outlier removal k=" +
                                      std::to_string(co.sor_k) + " alpha=" + num(co.sor_alpha) +
                                      (co.register_icp ? ", icp registration" : ""));
    }
    return GM_OK;
  } catch (const SinkError& e) {
    return report(err, err_len, e.what);
  } catch (const std::exception& e) {
    return report(err, err_len, e.what());
  } catch (...) {
    return report(err, err_len, std::string("reader 'cloud': unknown error reading '") + source + "'");
  }
}

const gm_reader_api kApi = {sizeof(gm_reader_api), "pcd", "", &read_cloud};

const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_READER, "cloud", GRASPMAP_VERSION,
                              "point clouds (pcd; ply with --reader cloud) via PCL: nan/range/roi crop, outlier "
                              "removal k=30 alpha=1, icp for several views, voxel occupancy in double",
                              &kApi};

}  // namespace

extern "C" GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
