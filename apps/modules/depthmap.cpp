// `graspmap depthmap`: depth images of a target for learned grasp planners.
// A mesh is ray cast exactly, triangle by triangle (io/mesh_raycast.hpp,
// Embree); any other target (octree, built-in, cloud, a map.ot written by
// `plan`, or a mesh with --from-voxels) is voxelised and its surface voxels
// ray cast (io/voxel_raycast.hpp), from a pinhole camera given on the command
// line. Written:
//   depth.npy     float32 H x W, z-depth along the optical axis in metres, 0 where no surface
//   depth.png     16-bit grey, the same depth in millimetres (rounded), 0 where no surface
//   mask.png      8-bit grey, 255 where the surface is, 0 elsewhere
//   camera.intr   the intrinsics as GQ-CNN / autolab_core's CameraIntrinsics JSON
//   camera_pose.json  the camera's pose: world-from-camera rotation and translation
// Camera frame: OpenCV (x right, y down, z forward); pixel (u, v) is the
// centre of column u, row v, so its ray is ((u - cx)/fx, (v - cy)/fy, 1).
// Built as the module graspmap_cmd_depthmap.so (../graspmap/command_module.hpp),
// so that only this command loads assimp and Embree.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/mesh.hpp"
#include "graspmap/io/mesh_raycast.hpp"
#include "graspmap/io/png_write.hpp"
#include "graspmap/io/reader_options.hpp"
#include "graspmap/io/voxel_raycast.hpp"
#include "graspmap/core/text.hpp"
#include "graspmap/surface.hpp"
#include "graspmap/target.hpp"
#include "graspmap/core/voxel_set.hpp"
#include "graspmap/plan/exporters.hpp"
#include "command_errors.hpp"
#include "command_module.hpp"
#include "depth_presets.hpp"
#include "options.hpp"
#include "plugin_notes.hpp"

namespace graspmap::app {

namespace {

std::string encode_npy_f32(uint32_t h, uint32_t w, const std::vector<float>& v) {
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(h) + ", " +
                     std::to_string(w) + "), }";
  size_t total = 10 + dict.size() + 1;
  dict.append((64 - total % 64) % 64, ' ');
  dict += '\n';
  std::string out = "\x93NUMPY";
  out += char(1), out += char(0);
  out += char(dict.size() & 0xff), out += char(dict.size() >> 8);
  out += dict;
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));  // little-endian hosts
  return out;
}

Vec3 vec(const std::vector<double>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

int run_depthmap(const DepthOptions& o) {
  // The camera.
  const DepthCameraPreset* preset = nullptr;
  for (const DepthCameraPreset& p : kDepthCameraPresets)
    if (o.camera == p.name) preset = &p;
  if (!preset)
    throw std::runtime_error("unknown camera preset '" + o.camera + "'; presets: " + depth_presets_help() +
                             " (or set --width --height --fx --fy --cx --cy)");
  int W = o.width > 0 ? o.width : preset->width, H = o.height > 0 ? o.height : preset->height;
  double fx = std::isnan(o.fx) ? preset->fx : o.fx, fy = std::isnan(o.fy) ? preset->fy : o.fy;
  double cx = std::isnan(o.cx) ? (o.width > 0 ? (W - 1) / 2.0 : preset->cx) : o.cx;
  double cy = std::isnan(o.cy) ? (o.height > 0 ? (H - 1) / 2.0 : preset->cy) : o.cy;
  if (W < 1 || H < 1 || W > 16384 || H > 16384) throw std::runtime_error("--width and --height must be 1 to 16384 pixels");
  for (double f : {fx, fy})
    if (!(f > 0) || !std::isfinite(f)) throw std::runtime_error("--fx and --fy must be finite numbers of pixels > 0");
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw std::runtime_error("--cx and --cy must be finite");
  // The pose: world-from-camera rotation R (columns: camera x, y, z) and position.
  Vec3 eye, cxw, cyw, czw;
  if (!o.pose.empty()) {
    if (!o.eye.empty() || !o.look_at.empty())
      throw std::runtime_error("give either --pose or --eye with --look-at, not both");
    double qw = o.pose[3], qx = o.pose[4], qy = o.pose[5], qz = o.pose[6];
    double n = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
    if (!(n > 0) || !std::isfinite(n)) throw std::runtime_error("--pose: the quaternion QW QX QY QZ must be non-zero");
    qw /= n, qx /= n, qy /= n, qz /= n;
    eye = {o.pose[0], o.pose[1], o.pose[2]};
    cxw = {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qw * qz), 2 * (qx * qz - qw * qy)};
    cyw = {2 * (qx * qy - qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + qw * qx)};
    czw = {2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx * qx + qy * qy)};
  } else {
    if (o.eye.empty() || o.look_at.empty())
      throw std::runtime_error("the camera pose is missing: give --eye X Y Z --look-at X Y Z [--up X Y Z], or "
                               "--pose X Y Z QW QX QY QZ");
    eye = vec(o.eye);
    Vec3 f = vec(o.look_at) - eye;
    if (!(norm(f) > 0)) throw std::runtime_error("--look-at must differ from --eye");
    czw = normalized(f);
    Vec3 up = vec(o.up);
    Vec3 u = up - dot(up, czw) * czw;
    if (!(norm(u) > 1e-9 * norm(up)))
      throw std::runtime_error("--up is parallel to the viewing direction; give another --up");
    cyw = -1.0 * normalized(u);
    cxw = cross(cyw, czw);
  }
  // The surface to cast against: a mesh's own triangles (exact depth, Embree),
  // or the surface voxels of any other target (and of a mesh with
  // --from-voxels), whose faces are what the planners would see of the map.
  PluginRegistry reg;
  reg.discover(o.plugin_dirs);
  report_plugin_notes(reg, o.quiet);
  std::vector<std::pair<std::string, std::string>> geometry;
  if (!std::isnan(o.leaf)) geometry.push_back({"leaf", exact_text(o.leaf)});
  if (!o.units.empty()) geometry.push_back({"units", o.units});
  if (!std::isnan(o.scale)) geometry.push_back({"scale", exact_text(o.scale)});
  if (!o.transform.empty()) geometry.push_back({"transform", o.transform});
  const std::string reader = reg.reader_for(o.target, o.reader).name;
  const bool exact_mesh = reader == std::string("mesh") && !o.from_voxels;
  std::string surface_what;
  std::unique_ptr<io::MeshScene> mesh_scene;
  std::unique_ptr<io::VoxelScene> voxel_scene;
  double h = 0;
  if (exact_mesh) {
    io::GeometryOptions geo;
    for (const auto& kv : geometry)
      if (kv.first != "leaf") io::take_geometry_option(geo, kv.first, kv.second, reader);
    io::TriMesh mesh = io::load_mesh(o.target, geo);
    mesh_scene = std::make_unique<io::MeshScene>(mesh);
    surface_what = std::to_string(mesh.triangles.size()) + " triangles, exact ray cast (Embree)";
  } else {
    TargetRequest req{o.target, o.reader, geometry};
    VoxelSet set = read_target(reg, req, nullptr);
    h = set.leaf;
    OccupancyGrid grid = build_grid(set, 1);
    set = VoxelSet{};
    Surface surf = extract_surface(grid);
    if (surf.voxels.empty()) throw std::runtime_error("the target '" + o.target + "' has no occupied voxel");
    voxel_scene = std::make_unique<io::VoxelScene>(surf.voxels, h);
    surface_what = "leaf " + number_text(h) + " m, " + std::to_string(surf.voxels.size()) + " surface voxels";
  }
  // Cast one ray per pixel.
  std::vector<float> depth(size_t(W) * size_t(H), 0.0f);
  std::vector<uint16_t> mm(depth.size(), 0);
  std::vector<uint8_t> mask(depth.size(), 0);
#pragma omp parallel for schedule(dynamic, 4)
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      double a = (u - cx) / fx, b = (v - cy) / fy;
      Vec3 d = a * cxw + b * cyw + czw;  // camera z component 1: t is the z-depth
      bool hit = false;
      double t = 0;
      if (mesh_scene) {
        io::MeshHit mh = mesh_scene->cast(eye, d);
        hit = mh.hit, t = mh.t;
      } else {
        io::RayHit vh = voxel_scene->cast(eye, d);
        hit = vh.hit, t = vh.t;
      }
      if (!hit || !(t > 0)) continue;
      size_t p = size_t(v) * size_t(W) + size_t(u);
      depth[p] = float(t);
      mm[p] = uint16_t(std::min(65535.0, std::round(t * 1000.0)));
      mask[p] = 255;
    }
  size_t valid = 0;
  double dmin = INFINITY, dmax = 0;
  for (size_t p = 0; p < depth.size(); ++p)
    if (mask[p]) ++valid, dmin = std::min(dmin, double(depth[p])), dmax = std::max(dmax, double(depth[p]));
  // Files, each written atomically.
  make_output_dirs(o.out);
  nlohmann::ordered_json intr;
  const std::string frame = o.frame.empty() ? o.camera : o.frame;
  intr["_frame"] = frame;
  intr["_fx"] = fx;
  intr["_fy"] = fy;
  intr["_cx"] = cx;
  intr["_cy"] = cy;
  intr["_skew"] = 0.0;
  intr["_height"] = H;
  intr["_width"] = W;
  intr["_K"] = {{fx, 0.0, cx}, {0.0, fy, cy}, {0.0, 0.0, 1.0}};
  nlohmann::ordered_json pose;
  pose["frame"] = frame;
  pose["convention"] = "OpenCV camera frame (x right, y down, z forward); p_world = R p_camera + t";
  pose["R"] = {{cxw.x, cyw.x, czw.x}, {cxw.y, cyw.y, czw.y}, {cxw.z, cyw.z, czw.z}};
  pose["t"] = {eye.x, eye.y, eye.z};
  pose["target"] = o.target;
  pose["reader"] = reader;
  pose["surface"] = exact_mesh ? "mesh triangles" : "surface voxels";
  if (!exact_mesh) pose["resolution"] = h;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"depth.npy", encode_npy_f32(uint32_t(H), uint32_t(W), depth)},
      {"depth.png", io::encode_png_grey16(uint32_t(W), uint32_t(H), mm)},
      {"mask.png", io::encode_png_grey8(uint32_t(W), uint32_t(H), mask)},
      {"camera.intr", intr.dump(2) + "\n"},
      {"camera_pose.json", pose.dump(2) + "\n"},
  };
  for (const auto& f : files) io::write_file_atomically(o.out + "/" + f.first, f.second);
  if (!o.quiet) {
    std::printf("target   %s (reader %s), %s\n", o.target.c_str(), reader.c_str(), surface_what.c_str());
    std::printf("camera   %s: %d x %d, fx %s fy %s cx %s cy %s; at (%s, %s, %s)\n", frame.c_str(), W, H,
                number_text(fx).c_str(), number_text(fy).c_str(), number_text(cx).c_str(), number_text(cy).c_str(), number_text(eye.x).c_str(),
                number_text(eye.y).c_str(), number_text(eye.z).c_str());
    if (valid)
      std::printf("depth    %zu of %zu pixels see the surface, %.4f to %.4f m\n", valid, depth.size(), dmin, dmax);
    else
      std::printf("depth    no pixel sees the surface: check --eye, --look-at and the target's extent\n");
    std::printf("wrote\n");
    for (const auto& f : files) std::printf("  %s/%s\n", o.out.c_str(), f.first.c_str());
  }
  return 0;
}

}  // namespace graspmap::app

extern "C" int graspmap_command_run(const void* options) {
  using namespace graspmap::app;
  return run_reporting_failures([&] { return run_depthmap(*static_cast<const DepthOptions*>(options)); },
                                [] { return true; });
}
