// Analytic solids and their row-by-row voxelisation (builtin_shapes.hpp).
#include "graspmap/io/builtin_shapes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace graspmap::io {

namespace {

void require_positive(double v, const char* what) {
  if (!std::isfinite(v) || !(v > 0))
    throw std::invalid_argument(std::string("built-in solid: ") + what + " must be finite and > 0");
}

Vec3 to_local(const Pose& p, Vec3 w) {
  Vec3 d = w - p.origin;
  return {dot(p.x, d), dot(p.y, d), dot(p.z, d)};
}

// Squares are compared throughout so no sqrt decides a boundary where it
// can be avoided (only the frustum needs rho itself).
bool inside_local(const Solid& s, double x, double y, double z) {
  switch (s.kind) {
    case SolidKind::Box:
      return std::fabs(x) <= s.a && std::fabs(y) <= s.b && std::fabs(z) <= s.c;
    case SolidKind::Cylinder:
      return std::fabs(z) <= s.b && x * x + y * y <= s.a * s.a;
    case SolidKind::Tube: {
      if (std::fabs(z) > s.c) return false;
      double r2 = x * x + y * y;
      return r2 >= s.a * s.a && r2 <= s.b * s.b;
    }
    case SolidKind::Sphere:
      return x * x + y * y + z * z <= s.a * s.a;
    case SolidKind::Dish: {
      // Normal distance to z = g(rho) to first order: |z - g| / sqrt(1 + g'^2).
      double r2 = x * x + y * y;
      if (r2 > s.a * s.a) return false;
      double dz = z - r2 / (4 * s.b);
      double half = 0.5 * s.c;
      return dz * dz <= half * half * (1 + r2 / (4 * s.b * s.b));
    }
    case SolidKind::FrustumShell: {
      // The cone's normal distance is |rho - r(z)| * cos(alpha), with
      // cos^2(alpha) = L^2 / (L^2 + (r1 - r0)^2).
      if (z < 0 || z > s.c) return false;
      double dr = std::sqrt(x * x + y * y) - (s.a + (s.b - s.a) * (z / s.c));
      double half = 0.5 * s.d, slope = s.b - s.a;
      return dr * dr * (s.c * s.c) <= half * half * (s.c * s.c + slope * slope);
    }
    case SolidKind::Horn: {
      if (z < 0 || z > s.c) return false;
      double u = 1 - z / s.c, r = s.b + (s.a - s.b) * (u * u);
      return x * x + y * y <= r * r;
    }
  }
  return false;
}

// Local bounding box per kind, conservative (the voxeliser adds one voxel more).
Aabb local_bounds(const Solid& s) {
  switch (s.kind) {
    case SolidKind::Box:
      return {{-s.a, -s.b, -s.c}, {s.a, s.b, s.c}};
    case SolidKind::Cylinder:
      return {{-s.a, -s.a, -s.b}, {s.a, s.a, s.b}};
    case SolidKind::Tube:
      return {{-s.b, -s.b, -s.c}, {s.b, s.b, s.c}};
    case SolidKind::Sphere:
      return {{-s.a, -s.a, -s.a}, {s.a, s.a, s.a}};
    case SolidKind::Dish: {
      double pad = 0.5 * s.c * std::sqrt(1 + s.a * s.a / (4 * s.b * s.b));
      return {{-s.a, -s.a, -pad}, {s.a, s.a, s.a * s.a / (4 * s.b) + pad}};
    }
    case SolidKind::FrustumShell: {
      double slope = (s.b - s.a) / s.c;
      double r = std::max(s.a, s.b) + 0.5 * s.d * std::sqrt(1 + slope * slope);
      return {{-r, -r, 0}, {r, r, s.c}};
    }
    case SolidKind::Horn: {
      double r = std::max(s.a, s.b);
      return {{-r, -r, 0}, {r, r, s.c}};
    }
  }
  return {};
}

struct Range {
  int64_t lo[3], hi[3];  // inclusive voxel index ranges
};

Range index_range(const Aabb& b, double h) {
  // One voxel of slack each side absorbs rounding in the bounds and in the
  // centres; membership is still decided exactly by contains().
  Range r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = int64_t(std::floor(b.lo[a] / h)) - 1;
    r.hi[a] = int64_t(std::floor(b.hi[a] / h)) + 1;
  }
  return r;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

Pose pose_along(Vec3 origin, Vec3 axis) {
  double n = norm(axis);
  if (!std::isfinite(n) || !(n > 0)) throw std::invalid_argument("built-in solid: axis must be a finite non-zero vector");
  Pose p;
  p.origin = origin;
  p.z = {axis.x / n, axis.y / n, axis.z / n};
  // Reference: the world axis with the smallest |component| (ties x, y, z).
  // For a world axis every product below is exact, so the frame is exact.
  Vec3 t{1, 0, 0};
  double ax = std::fabs(p.z.x), ay = std::fabs(p.z.y), az = std::fabs(p.z.z);
  if (ay < ax && ay <= az) t = {0, 1, 0};
  else if (az < ax && az < ay) t = {0, 0, 1};
  p.x = normalized(t - dot(t, p.z) * p.z);
  p.y = cross(p.z, p.x);
  return p;
}

Solid make_box(Vec3 size, Pose pose) {
  require_positive(size.x, "box size x");
  require_positive(size.y, "box size y");
  require_positive(size.z, "box size z");
  return {SolidKind::Box, 0.5 * size.x, 0.5 * size.y, 0.5 * size.z, 0, pose};
}

Solid box_between(Vec3 lo, Vec3 hi) {
  Pose p;
  p.origin = 0.5 * (lo + hi);
  return make_box(hi - lo, p);
}

Solid make_cylinder(double radius, double length, Pose pose) {
  require_positive(radius, "cylinder radius");
  require_positive(length, "cylinder length");
  return {SolidKind::Cylinder, radius, 0.5 * length, 0, 0, pose};
}

Solid cylinder_between(Vec3 a, Vec3 b, double radius) {
  return make_cylinder(radius, norm(b - a), pose_along(0.5 * (a + b), b - a));
}

Solid make_tube(double r_in, double r_out, double length, Pose pose) {
  require_positive(r_out, "tube outer radius");
  require_positive(length, "tube length");
  if (!std::isfinite(r_in) || r_in < 0 || !(r_in < r_out))
    throw std::invalid_argument("built-in solid: tube inner radius must be in [0, outer radius)");
  return {SolidKind::Tube, r_in, r_out, 0.5 * length, 0, pose};
}

Solid make_sphere(double radius, Pose pose) {
  require_positive(radius, "sphere radius");
  return {SolidKind::Sphere, radius, 0, 0, 0, pose};
}

Solid make_dish(double aperture_radius, double focal_length, double thickness, Pose pose) {
  require_positive(aperture_radius, "dish aperture radius");
  require_positive(focal_length, "dish focal length");
  require_positive(thickness, "dish thickness");
  return {SolidKind::Dish, aperture_radius, focal_length, thickness, 0, pose};
}

Solid make_frustum_shell(double r0, double r1, double length, double thickness, Pose pose) {
  if (!std::isfinite(r0) || r0 < 0 || !std::isfinite(r1) || r1 < 0)
    throw std::invalid_argument("built-in solid: frustum radii must be finite and >= 0");
  require_positive(length, "frustum length");
  require_positive(thickness, "frustum wall thickness");
  return {SolidKind::FrustumShell, r0, r1, length, thickness, pose};
}

bool contains(const Solid& s, Vec3 p) {
  Vec3 l = to_local(s.pose, p);
  return inside_local(s, l.x, l.y, l.z);
}

bool contains(const Shape& shape, Vec3 p) {
  for (const Part& part : shape.parts)
    if (contains(part.solid, p)) return true;
  return false;
}

Aabb bounds_of(const Solid& s) {
  Aabb l = local_bounds(s), w;
  bool first = true;
  for (int c = 0; c < 8; ++c) {
    double lx = (c & 1) ? l.hi.x : l.lo.x, ly = (c & 2) ? l.hi.y : l.lo.y, lz = (c & 4) ? l.hi.z : l.lo.z;
    const Pose& p = s.pose;
    Vec3 q{p.origin.x + p.x.x * lx + p.y.x * ly + p.z.x * lz, p.origin.y + p.x.y * lx + p.y.y * ly + p.z.y * lz,
           p.origin.z + p.x.z * lx + p.y.z * ly + p.z.z * lz};
    if (first) {
      w = {q, q};
      first = false;
    }
    w.lo = {std::min(w.lo.x, q.x), std::min(w.lo.y, q.y), std::min(w.lo.z, q.z)};
    w.hi = {std::max(w.hi.x, q.x), std::max(w.hi.y, q.y), std::max(w.hi.z, q.z)};
  }
  return w;
}

Solid make_horn(double r_base, double r_tip, double length, Pose pose) {
  require_positive(r_base, "horn base radius");
  require_positive(r_tip, "horn tip radius");
  require_positive(length, "horn length");
  return {SolidKind::Horn, r_base, r_tip, length, 0, pose};
}

double voxelize_work(const Shape& shape, double leaf) {
  double work = 0;
  for (const Part& part : shape.parts) {
    Aabb b = bounds_of(part.solid);
    double cells = 1;
    for (int a = 0; a < 3; ++a) cells *= std::floor(b.hi[a] / leaf) - std::floor(b.lo[a] / leaf) + 3;
    work += cells;
  }
  return work;
}

void check_leaf(const Shape& shape, double leaf) {
  if (!std::isfinite(leaf) || !(leaf > 0))
    throw std::invalid_argument("built-in target: leaf must be finite and > 0, got " + fmt("%g", leaf));
  const double axis_limit = 2e9, work_limit = 1e10;
  const char* names = "xyz";
  for (const Part& part : shape.parts) {
    Aabb b = bounds_of(part.solid);
    for (int a = 0; a < 3; ++a) {
      double lo = b.lo[a] / leaf, hi = b.hi[a] / leaf;
      if (hi - lo > axis_limit || std::fabs(lo) > axis_limit || std::fabs(hi) > axis_limit)
        throw std::invalid_argument("built-in target '" + shape.name + "' at leaf " + fmt("%g", leaf) +
                                    " m: part '" + part.name + "' reaches voxel index about " +
                                    fmt("%.3g", std::max(std::fabs(lo), std::fabs(hi))) + " and spans about " +
                                    fmt("%.3g", hi - lo) + " voxels along " + names[a] +
                                    " (limit 2e9, the 32-bit index range); use a larger leaf");
    }
  }
  double work = voxelize_work(shape, leaf);
  if (work > work_limit)
    throw std::invalid_argument("built-in target '" + shape.name + "' at leaf " + fmt("%g", leaf) +
                                " m would test about " + fmt("%.3g", work) +
                                " voxel centres (limit 1e10); use a larger leaf");
}

void voxelize_runs(const Shape& shape, double leaf,
                   const std::function<void(const Index3& min, uint32_t length)>& row) {
  check_leaf(shape, leaf);
  const double h = leaf;
  std::vector<Range> ranges;
  int64_t klo = INT64_MAX, khi = INT64_MIN;
  for (const Part& part : shape.parts) {
    ranges.push_back(index_range(bounds_of(part.solid), h));
    klo = std::min(klo, ranges.back().lo[2]);
    khi = std::max(khi, ranges.back().hi[2]);
  }
  std::vector<size_t> active;
  std::vector<std::pair<int64_t, int64_t>> runs;  // inclusive [i0, i1]
  for (int64_t k = klo; k <= khi; ++k) {
    active.clear();
    int64_t jlo = INT64_MAX, jhi = INT64_MIN;
    for (size_t p = 0; p < ranges.size(); ++p)
      if (ranges[p].lo[2] <= k && k <= ranges[p].hi[2]) {
        active.push_back(p);
        jlo = std::min(jlo, ranges[p].lo[1]);
        jhi = std::max(jhi, ranges[p].hi[1]);
      }
    const double zc = voxel_centre(int32_t(k), h);
    for (int64_t j = jlo; j <= jhi; ++j) {
      const double yc = voxel_centre(int32_t(j), h);
      runs.clear();
      // Each part yields ascending runs over its own x range only.
      for (size_t p : active) {
        const Range& r = ranges[p];
        if (j < r.lo[1] || j > r.hi[1]) continue;
        const Solid& s = shape.parts[p].solid;
        int64_t start = -1;
        bool open = false;
        for (int64_t i = r.lo[0]; i <= r.hi[0]; ++i) {
          Vec3 l = to_local(s.pose, {voxel_centre(int32_t(i), h), yc, zc});
          bool in = inside_local(s, l.x, l.y, l.z);
          if (in && !open) start = i;
          if (!in && open) runs.push_back({start, i - 1});
          open = in;
        }
        if (open) runs.push_back({start, r.hi[0]});
      }
      if (runs.empty()) continue;
      // Union of the parts' runs: sort, then merge overlapping or touching.
      std::sort(runs.begin(), runs.end());
      int64_t a = runs[0].first, b = runs[0].second;
      for (size_t q = 1; q <= runs.size(); ++q) {
        if (q < runs.size() && runs[q].first <= b + 1) {
          b = std::max(b, runs[q].second);
          continue;
        }
        row(Index3{int32_t(a), int32_t(j), int32_t(k)}, uint32_t(b - a + 1));
        if (q < runs.size()) {
          a = runs[q].first;
          b = runs[q].second;
        }
      }
    }
  }
}

VoxelSet voxelize(const Shape& shape, double leaf) {
  VoxelSet set;
  set.leaf = leaf;
  set.info["shape"] = shape.description;
  voxelize_runs(shape, leaf, [&](const Index3& min, uint32_t length) {
    VoxelBox box;
    box.min = min;
    box.size[0] = length;
    set.boxes.push_back(box);
  });
  return set;
}

// ---- the catalogue: builtin:satellite and the sized analytic shapes -------

Shape satellite() {
  // Metres; bus centred on the origin, +z up. Part boundaries sit on multiples
  // of 1 cm so that no voxel centre at 1 cm, 5 mm, ... lies on a box face.
  Shape s;
  s.name = "satellite";
  s.description =
      "procedural satellite: bus 1.0x1.0x1.2 m, one solar wing of two 0.8x0.7x0.02 m panels on a 4 cm yoke, "
      "0.9 m parabolic dish tilted ~20 deg on a 6 cm mast, 1.5 m boom of 4 cm with a 10 cm tip mass, "
      "3 cm grapple bar, launch-adapter ring (2.5 cm wall, 2 cm lip), engine nozzle (2 cm wall)";
  auto add = [&](const char* name, Solid solid) { s.parts.push_back({name, solid}); };
  add("bus", box_between({-0.5, -0.5, -0.6}, {0.5, 0.5, 0.6}));
  // Solar wing on +y, in the y-z plane, offset up by 0.1 m so the bus is not
  // symmetric under z -> -z; the 2 cm hinge gap and the hinges are grasp edges.
  add("solar yoke", cylinder_between({0, 0.5, 0.1}, {0, 0.8, 0.1}, 0.02));
  add("solar panel inner", box_between({-0.01, 0.8, -0.25}, {0.01, 1.6, 0.45}));
  add("solar hinge low", box_between({-0.02, 1.6, -0.2}, {0.02, 1.62, -0.12}));
  add("solar hinge high", box_between({-0.02, 1.6, 0.32}, {0.02, 1.62, 0.4}));
  add("solar panel outer", box_between({-0.01, 1.62, -0.25}, {0.01, 2.42, 0.45}));
  // Dish on the top face, axis tilted ~20 deg towards +x (tan 20 = 0.364): the
  // one non-axis-aligned part, so normals and rolls meet a general surface.
  add("dish mast", cylinder_between({0.2, -0.2, 0.55}, {0.2, -0.2, 0.8}, 0.03));
  add("dish", make_dish(0.45, 0.35, 0.02, pose_along({0.2, -0.2, 0.79}, {0.364, 0, 1})));
  // Boom along -x from the -x face, with a cubic tip mass.
  add("boom", cylinder_between({-0.45, -0.3, 0.4}, {-2.0, -0.3, 0.4}, 0.02));
  add("boom tip mass", box_between({-2.1, -0.35, 0.35}, {-2.0, -0.25, 0.45}));
  // Grapple bar (3 cm square rail on two standoffs) on the +x face.
  add("grapple bar", box_between({0.58, 0.18, -0.35}, {0.61, 0.21, 0.15}));
  add("grapple standoff low", box_between({0.5, 0.18, -0.35}, {0.58, 0.21, -0.32}));
  add("grapple standoff high", box_between({0.5, 0.18, 0.12}, {0.58, 0.21, 0.15}));
  // Bottom: launch-adapter ring with an outward lip, engine nozzle inside it.
  add("adapter ring", make_tube(0.275, 0.30, 0.08, pose_along({0, 0, -0.64}, {0, 0, 1})));
  add("adapter ring lip", make_tube(0.275, 0.33, 0.02, pose_along({0, 0, -0.69}, {0, 0, 1})));
  add("nozzle mount", make_cylinder(0.09, 0.04, pose_along({0, 0, -0.62}, {0, 0, 1})));
  add("nozzle", make_frustum_shell(0.18, 0.07, 0.31, 0.02, pose_along({0, 0, -0.95}, {0, 0, 1})));
  return s;
}

Shape pyramid() {
  Shape s;
  s.name = "pyramid";
  s.description =
      "adversarial pyramid (thesis chapter 6): horn along +z, 0.5 m long, diameter 0.2 m at z = 0 to 0.02 m at "
      "z = 0.5, radius 0.01 + 0.09 (1 - z/0.5)^2";
  s.parts.push_back({"horn", make_horn(0.1, 0.01, 0.5)});
  return s;
}

Shape boom_array(double length, double span, double height) {
  // Metres: a small bus at the origin, a long thin boom along +x and a wide,
  // thin solar array across its far end (the y-z plane). The bounding box,
  // length x span x height, is almost all empty: the target of the sparse
  // layout (docs/targets.md). Fixed sizes sit on multiples of 1 cm.
  Shape s;
  s.name = "boom-array";
  s.description = "procedural boom and array: 0.4 m bus, " + fmt("%g", length) +
                  " m boom of 4 cm square along +x, " + fmt("%g", span) + " x " + fmt("%g", height) +
                  " m solar array of 2 cm at its end (y-z plane)";
  s.parts.push_back({"bus", box_between({-0.2, -0.2, -0.2}, {0.2, 0.2, 0.2})});
  s.parts.push_back({"boom", box_between({0.2, -0.02, -0.02}, {0.2 + length, 0.02, 0.02})});
  s.parts.push_back({"array", box_between({0.2 + length, -span / 2, -height / 2},
                                          {0.22 + length, span / 2, height / 2})});
  return s;
}

const char* builtin_forms() {
  return "builtin:satellite, builtin:pyramid, builtin:box[:AxBxC], builtin:cylinder[:R:L], builtin:sphere[:R], "
         "builtin:boom-array[:L:W:H] (metres, finite and > 0)";
}

namespace {

[[noreturn]] void malformed(const std::string& source, const std::string& why) {
  throw std::invalid_argument("malformed built-in target '" + source + "': " + why + "; accepted forms: " +
                              builtin_forms());
}

// Splits on `sep`, keeping empty pieces so that "0.3xx0.1" is refused.
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep) out.emplace_back();
    else out.back() += c;
  }
  return out;
}

// A plain decimal number (no hex, inf, nan, blanks), finite and > 0.
double size_of(const std::string& source, const std::string& token) {
  bool ok = !token.empty() && token.find_first_not_of("0123456789.eE+-") == std::string::npos;
  char* end = nullptr;
  double v = ok ? std::strtod(token.c_str(), &end) : 0;
  if (!ok || end != token.c_str() + token.size() || !std::isfinite(v) || !(v > 0))
    malformed(source, "size '" + token + "' is not a finite number > 0");
  return v;
}

}  // namespace

Shape builtin_shape(const std::string& source) {
  const std::string prefix = "builtin:";
  if (source.compare(0, prefix.size(), prefix) != 0) malformed(source, "it does not start with 'builtin:'");
  std::string rest = source.substr(prefix.size());
  size_t colon = rest.find(':');
  std::string name = rest.substr(0, colon);
  bool has_args = colon != std::string::npos;
  std::string args = has_args ? rest.substr(colon + 1) : "";
  Shape s;
  s.name = name;
  if (name == "satellite") {
    if (has_args) malformed(source, "builtin:satellite takes no sizes");
    return satellite();
  }
  if (name == "pyramid") {
    if (has_args) malformed(source, "builtin:pyramid takes no sizes");
    return pyramid();
  }
  // The sizes after the name, separated by `sep`, into v[0..n) (defaults
  // kept when there are none).
  auto sizes = [&](char sep, double* v, size_t n, const char* why) {
    if (!has_args) return;
    std::vector<std::string> t = split(args, sep);
    if (t.size() != n) malformed(source, why);
    for (size_t a = 0; a < n; ++a) v[a] = size_of(source, t[a]);
  };
  if (name == "box") {
    double v[3] = {0.3, 0.2, 0.1};
    sizes('x', v, 3, "a box needs three sizes AxBxC");
    s.parts.push_back({"box", make_box({v[0], v[1], v[2]})});
    s.description = "solid box " + fmt("%g", v[0]) + " x " + fmt("%g", v[1]) + " x " + fmt("%g", v[2]) +
                    " m centred at the origin";
    return s;
  }
  if (name == "cylinder") {
    double v[2] = {0.1, 0.3};
    sizes(':', v, 2, "a cylinder needs a radius and a length R:L");
    const double r = v[0], len = v[1];
    s.parts.push_back({"cylinder", make_cylinder(r, len)});
    s.description = "solid cylinder radius " + fmt("%g", r) + " m, length " + fmt("%g", len) +
                    " m, axis z, centred at the origin";
    return s;
  }
  if (name == "sphere") {
    double r = 0.1;
    sizes(':', &r, 1, "a sphere needs one radius R");
    s.parts.push_back({"sphere", make_sphere(r)});
    s.description = "solid sphere radius " + fmt("%g", r) + " m centred at the origin";
    return s;
  }
  if (name == "boom-array") {
    double v[3] = {20, 4, 0.5};
    sizes(':', v, 3, "a boom-array needs the boom length, the array span and height L:W:H");
    return boom_array(v[0], v[1], v[2]);
  }
  malformed(source, "unknown built-in shape '" + name + "'");
}

}  // namespace graspmap::io
