// Small fixed-order vector arithmetic shared by every path.
//
// The spec fixes the evaluation order of every expression (section 7), so the
// frame, the membership test and the ray end points are written out here once,
// component by component, and used by the fast path, the reference path and
// the tests alike. Compile with -ffp-contract=off.
#pragma once

#include <cmath>
#include <cstdint>

#include "graspmap/core/hd.hpp"

namespace graspmap {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  GM_HD double operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
};

GM_HD inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
GM_HD inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
GM_HD inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
GM_HD inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
GM_HD inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
GM_HD inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
GM_HD inline Vec3 normalized(Vec3 a) {
  double n = norm(a);
  return {a.x / n, a.y / n, a.z / n};
}

// Integer voxel index (spec section 1): the half-open cell [i*h, (i+1)*h).
struct Index3 {
  int32_t i = 0, j = 0, k = 0;
  GM_HD bool operator==(const Index3& o) const { return i == o.i && j == o.j && k == o.k; }
  GM_HD bool operator!=(const Index3& o) const { return !(*this == o); }
};

// The spec's voxel order: ascending k, then j, then i (x fastest), the order
// of the grid's words and of every per-voxel output.
inline bool in_voxel_order(const Index3& a, const Index3& b) {
  return a.k != b.k ? a.k < b.k : a.j != b.j ? a.j < b.j : a.i < b.i;
}

// Centre coordinate of voxel index v along one axis: (v + 1/2) * h.
GM_HD inline double voxel_centre(int32_t v, double h) { return (double(v) + 0.5) * h; }
GM_HD inline Vec3 voxel_centre(Index3 v, double h) {
  return {voxel_centre(v.i, h), voxel_centre(v.j, h), voxel_centre(v.k, h)};
}

// The cell of a coordinate: floor(x / h), in double (spec section 1).
GM_HD inline int64_t cell_of(double x, double h) { return int64_t(std::floor(x / h)); }

// A gripper frame (spec section 3): origin o and axes x (closing), y
// (approach), z (binormal); a world point p has local coordinates R^T (p - o).
struct Frame {
  Vec3 o, x, y, z;
};

// Local coordinate of world point (qx,qy,qz) along axis a of a frame with
// origin o: a.x*(qx-o.x) + a.y*(qy-o.y) + a.z*(qz-o.z), left to right.
GM_HD inline double local_coord(const Vec3& a, const Vec3& o, double qx, double qy, double qz) {
  return a.x * (qx - o.x) + a.y * (qy - o.y) + a.z * (qz - o.z);
}

// An axis-aligned box in a gripper frame: [lo.x,hi.x] x [lo.y,hi.y] x [lo.z,hi.z].
struct Box {
  Vec3 lo, hi;
};

// Spec section 5: inclusive membership with tolerance eps on every face.
GM_HD inline bool box_contains(const Box& b, const Frame& f, double eps, double qx, double qy,
                         double qz) {
  double lx = local_coord(f.x, f.o, qx, qy, qz);
  if (lx < b.lo.x - eps || lx > b.hi.x + eps) return false;
  double ly = local_coord(f.y, f.o, qx, qy, qz);
  if (ly < b.lo.y - eps || ly > b.hi.y + eps) return false;
  double lz = local_coord(f.z, f.o, qx, qy, qz);
  return !(lz < b.lo.z - eps || lz > b.hi.z + eps);
}

// World point of local point (px,py,pz): o + x*px + y*py + z*pz, per component,
// left to right.
GM_HD inline Vec3 frame_point(const Frame& f, double px, double py, double pz) {
  return {f.o.x + f.x.x * px + f.y.x * py + f.z.x * pz,
          f.o.y + f.x.y * px + f.y.y * py + f.z.y * pz,
          f.o.z + f.x.z * px + f.y.z * py + f.z.z * pz};
}

}  // namespace graspmap
