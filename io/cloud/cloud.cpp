// The only translation unit that includes PCL (its headers compile slowly).
//
// GCC 12 reports -Warray-bounds inside Eigen's SSE packet loads that PCL's
// ICP (Umeyama, TransformationEstimationSVD) instantiates: a 16-byte load of
// a 3-float vector whose fourth lane Eigen never uses (a known false
// positive). It is a middle-end warning on inlined code, so marking the
// headers SYSTEM does not silence it; the pragma covers these headers only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "graspmap/core/text.hpp"
#include "graspmap/io/cloud.hpp"
#include "graspmap/io/pcd_header.hpp"
#include "graspmap/io/ply_check.hpp"

namespace graspmap::io {

bool take_cloud_option(CloudOptions& o, const std::string& key, const std::string& value) {
  if (take_geometry_option(o.geo, key, value, "cloud")) return true;
  if (key == "range") {
    std::vector<double> r = parse_numbers(key, value);
    if (r.size() != 2 || !(r[0] >= 0 && r[1] > r[0]))
      throw std::invalid_argument("cloud reader: range='" + value + "' must be MIN,MAX metres with 0 <= MIN < MAX");
    o.range_min = r[0], o.range_max = r[1];
  } else if (key == "roi" || key == "crop") {
    std::vector<double> r = parse_numbers(key, value);
    if (r.size() != 6 || r[0] > r[3] || r[1] > r[4] || r[2] > r[5])
      throw std::invalid_argument("cloud reader: " + key + "='" + value +
                                  "' must be XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX metres with each min <= max");
    o.has_roi = true;
    std::copy(r.begin(), r.end(), o.roi);
  } else if (key == "sor_k") {
    double k = parse_number(key, value);
    if (!(k >= 0 && k <= 1000 && k == std::floor(k)))
      throw std::invalid_argument("cloud reader: sor_k=" + value + " must be a whole number 0..1000 (0: no outlier removal)");
    o.sor_k = int(k);
  } else if (key == "sor_alpha") {
    double a = parse_number(key, value);
    if (!(a >= 0)) throw std::invalid_argument("cloud reader: sor_alpha=" + value + " must be >= 0");
    o.sor_alpha = a;
  } else if (key == "register") {
    if (value != "icp" && value != "none")
      throw std::invalid_argument("cloud reader: register=" + value + " must be icp or none");
    o.register_icp = value == "icp";
  } else if (key == "icp_distance") {
    double d = parse_number(key, value);
    if (!(d > 0)) throw std::invalid_argument("cloud reader: icp_distance=" + value + " must be > 0 (metres)");
    o.icp_max_distance = d;
  } else if (key == "icp_iterations") {
    double n = parse_number(key, value);
    if (!(n >= 1 && n <= 10000 && n == std::floor(n)))
      throw std::invalid_argument("cloud reader: icp_iterations=" + value + " must be a whole number 1..10000");
    o.icp_iterations = int(n);
  } else {
    return false;
  }
  return true;
}

std::vector<std::string> split_sources(const std::string& source) { return split_nonempty(source, ';'); }

namespace {

std::string lower_ext(const std::string& p) {
  size_t dot = p.rfind('.'), slash = p.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = p.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e;
}

std::vector<Vec3> read_xyz(const std::string& path, CloudViewStats& vs) {
  pcl::PCLPointCloud2 blob;
  std::string ext = lower_ext(path);
  int rc = -1;
  {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw std::runtime_error("cannot open cloud '" + path + "'");
    // PCL's readers dereference a null header on an empty file (found by
    // tests/fuzz/fuzz_cloud.cpp): refuse it here.
    const bool empty = std::fgetc(f) == EOF;
    std::fclose(f);
    if (empty) throw std::runtime_error("cloud '" + path + "' is empty; give a PCD or PLY point cloud");
  }
  if (ext == "pcd") {
    check_pcd_header(path);
    pcl::PCDReader r;
    rc = r.read(path, blob);
  } else if (ext == "ply") {
    check_ply_file(path, "cloud");
    pcl::PLYReader r;
    rc = r.read(path, blob);
  } else {
    throw std::runtime_error("cloud '" + path + "': unsupported format '" + ext + "' (the cloud reader reads pcd and ply)");
  }
  if (rc < 0) throw std::runtime_error("cannot read cloud '" + path + "': not a valid " + ext + " file");
  bool x = false, y = false, z = false;
  for (const auto& f : blob.fields) x |= f.name == "x", y |= f.name == "y", z |= f.name == "z";
  if (!(x && y && z)) throw std::runtime_error("cloud '" + path + "' has no x, y, z fields");
  // PCL's conversion trusts the blob's geometry (found by
  // tests/fuzz/fuzz_cloud.cpp: a zero width indexes an empty cloud, a short
  // field reads past the point): check it first.
  const uint64_t n = uint64_t(blob.width) * uint64_t(blob.height);
  if (n == 0) throw std::runtime_error("cloud '" + path + "' has no points (width x height is 0)");
  if (blob.point_step == 0 || uint64_t(blob.row_step) < uint64_t(blob.width) * blob.point_step ||
      uint64_t(blob.data.size()) < uint64_t(blob.row_step) * blob.height)
    throw std::runtime_error("cloud '" + path + "' is inconsistent: " + std::to_string(n) +
                             " points declared but the data or the point size does not hold them");
  for (const auto& f : blob.fields)
    if ((f.name == "x" || f.name == "y" || f.name == "z") &&
        (f.datatype != pcl::PCLPointField::FLOAT32 || f.count < 1 || uint64_t(f.offset) + 4 > blob.point_step))
      throw std::runtime_error("cloud '" + path + "': field " + f.name +
                               " must be a 4-byte float (TYPE F, SIZE 4) inside the point; fix the header");
  pcl::PointCloud<pcl::PointXYZ> c;
  pcl::fromPCLPointCloud2(blob, c);
  vs.points = c.size();
  std::vector<Vec3> out;
  out.reserve(c.size());
  for (const auto& p : c.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.push_back({double(p.x), double(p.y), double(p.z)});
  vs.finite = out.size();
  if (out.empty())
    throw std::runtime_error("cloud '" + path + "' has no finite point (" + std::to_string(vs.points) + " points, all NaN or infinite)");
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const std::vector<Vec3>& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) (*c)[i] = pcl::PointXYZ(float(pts[i].x), float(pts[i].y), float(pts[i].z));
  c->width = uint32_t(pts.size()), c->height = 1, c->is_dense = true;
  return c;
}

}  // namespace

CloudResult load_clouds(const std::vector<std::string>& paths, const CloudOptions& opt) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // errors come back as one line from us
  if (paths.empty()) throw std::runtime_error("cloud reader: no source");
  CloudResult res;
  std::vector<std::vector<Vec3>> views;
  for (const std::string& path : paths) {
    CloudViewStats vs;
    vs.path = path;
    std::vector<Vec3> pts = read_xyz(path, vs);
    const double s = opt.geo.units * opt.geo.scale;
    std::vector<Vec3> kept;
    kept.reserve(pts.size());
    for (const Vec3& p0 : pts) {
      Vec3 p{p0.x * s, p0.y * s, p0.z * s};
      double r = norm(p);
      if (r < opt.range_min || r > opt.range_max) continue;
      GeometryOptions only_t = opt.geo;
      only_t.units = 1, only_t.scale = 1;
      kept.push_back(apply_geometry(only_t, p));
    }
    vs.in_range = kept.size();
    if (opt.has_roi) {
      std::vector<Vec3> in;
      for (const Vec3& p : kept)
        if (p.x >= opt.roi[0] && p.y >= opt.roi[1] && p.z >= opt.roi[2] && p.x <= opt.roi[3] && p.y <= opt.roi[4] &&
            p.z <= opt.roi[5])
          in.push_back(p);
      kept.swap(in);
    }
    vs.in_roi = kept.size();
    if (kept.empty())
      throw std::runtime_error("cloud '" + path + "': no point left after the range and roi crops (" +
                               std::to_string(vs.finite) + " finite points)");
    if (opt.sor_k > 0 && kept.size() > size_t(opt.sor_k)) {
      pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
      sor.setInputCloud(to_pcl(kept));
      sor.setMeanK(opt.sor_k);
      sor.setStddevMulThresh(opt.sor_alpha);
      pcl::Indices idx;
      sor.filter(idx);
      std::sort(idx.begin(), idx.end());
      std::vector<Vec3> in;
      in.reserve(idx.size());
      for (auto i : idx) in.push_back(kept[size_t(i)]);
      vs.dropped_outliers = kept.size() - in.size();
      kept.swap(in);
    }
    vs.kept = kept.size();
    if (kept.empty()) throw std::runtime_error("cloud '" + path + "': the outlier filter dropped every point");
    views.push_back(std::move(kept));
    res.views.push_back(vs);
  }
  if (opt.register_icp && views.size() > 1) {
    auto target = to_pcl(views[0]);
    double maxd = std::isnan(opt.icp_max_distance) ? 5 * (std::isnan(opt.geo.leaf) ? 0.01 : opt.geo.leaf)
                                                   : opt.icp_max_distance;
    for (size_t v = 1; v < views.size(); ++v) {
      pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
      icp.setInputSource(to_pcl(views[v]));
      icp.setInputTarget(target);
      icp.setMaxCorrespondenceDistance(maxd);
      icp.setMaximumIterations(opt.icp_iterations);
      icp.setTransformationEpsilon(1e-10);
      pcl::PointCloud<pcl::PointXYZ> aligned;
      icp.align(aligned);
      Eigen::Matrix4d T = icp.getFinalTransformation().cast<double>();
      for (Vec3& p : views[v])
        p = {T(0, 0) * p.x + T(0, 1) * p.y + T(0, 2) * p.z + T(0, 3), T(1, 0) * p.x + T(1, 1) * p.y + T(1, 2) * p.z + T(1, 3),
             T(2, 0) * p.x + T(2, 1) * p.y + T(2, 2) * p.z + T(2, 3)};
      res.views[v].registered = true;
      res.views[v].icp_converged = icp.hasConverged();
      res.views[v].icp_fitness = icp.getFitnessScore(maxd);
      if (!icp.hasConverged())
        throw std::runtime_error("cloud '" + paths[v] + "': ICP registration onto '" + paths[0] +
                                 "' did not converge; check the overlap or raise icp_distance");
    }
  }
  for (auto& v : views) res.points.insert(res.points.end(), v.begin(), v.end());
  return res;
}

uint64_t voxelize_points(const std::vector<Vec3>& points, double h,
                         const std::function<void(const Index3& min, uint32_t length)>& run) {
  std::vector<Index3> cells;
  cells.reserve(points.size());
  for (const Vec3& p : points)
    cells.push_back({int32_t(cell_of(p.x, h)), int32_t(cell_of(p.y, h)), int32_t(cell_of(p.z, h))});
  std::sort(cells.begin(), cells.end(), in_voxel_order);
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  for (size_t s = 0; s < cells.size();) {
    size_t e = s + 1;
    while (e < cells.size() && cells[e].k == cells[s].k && cells[e].j == cells[s].j &&
           cells[e].i == cells[e - 1].i + 1)
      ++e;
    run(cells[s], uint32_t(e - s));
    s = e;
  }
  return cells.size();
}

}  // namespace graspmap::io
