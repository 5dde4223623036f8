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
#include "reader_common.hpp"

namespace {

using namespace graspmap;
using namespace graspmap::io;



int read_cloud(const char* source, const gm_option* options, size_t option_count, const gm_voxel_sink* sink,
               char* err, size_t err_len) {
  return graspmap::readers::guarded_read("cloud", source, sink, err, err_len, [&] {
    CloudOptions co;
    for (size_t o = 0; o < option_count; ++o) {
      std::string key = options[o].key ? options[o].key : "", value = options[o].value ? options[o].value : "";
      if (!take_cloud_option(co, key, value))
        throw std::runtime_error("reader 'cloud': unknown option '" + key +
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
    readers::send_resolution(sink, h, "cloud", num(h));
    uint64_t voxels =
        voxelize_points(cr.points, h, [&](const Index3& m, uint32_t len) { readers::send_run(sink, m, len, "cloud"); });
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
  });
}

}  // namespace

GM_DEFINE_READER("cloud", GRASPMAP_VERSION, "pcd", "",
                 "point clouds (pcd; ply with --reader cloud) via PCL: nan/range/roi crop, outlier "
                 "removal k=30 alpha=1, icp for several views, voxel occupancy in double",
                 &read_cloud)
