// The jaw-ray walk of spec section 5, shared by every path.
//
// A 3D DDA over the voxel lattice with the spec's tie rules: cells are
// half-open, the segment is closed, and the walk visits exactly the cells that
// hold at least one point of the segment, in the order it first reaches them.
// A coordinate within 1e-9*h of a face is on the face; an axis whose change
// over the segment is below 1e-9*h does not move. When axes moving in
// opposite directions cross faces at the same point, the point itself lies in
// a cell of its own (advanced on the rising axes, not yet on the falling ones),
// which is visited too.
//
// `occupied(i, j, k)` is the only thing a path supplies: the dense grid's
// accessor on the fast path, an octree search on the reference path.
#pragma once

#include <cmath>
#include <cstdint>

#include "graspmap/core/geometry.hpp"

namespace graspmap {

struct RayHit {
  bool hit = false;
  Index3 cell;
  double t = 0;  // fraction of the segment at which the hit cell is first reached
};

template <class Occupied>
GM_HD inline RayHit walk_segment(const Vec3& A, const Vec3& B, double h, Occupied&& occupied) {
  const double tol = 1e-9 * h;
  const double a[3] = {A.x, A.y, A.z};
  const double b[3] = {B.x, B.y, B.z};
  double d[3];
  int64_t cell[3], face[3];
  int dir[3];
  for (int ax = 0; ax < 3; ++ax) {
    d[ax] = b[ax] - a[ax];
    int64_t m = int64_t(std::floor(a[ax] / h));
    if (a[ax] >= double(m + 1) * h - tol) m += 1;  // on the upper face: the upper cell
    cell[ax] = m;
    dir[ax] = std::fabs(d[ax]) < tol ? 0 : (d[ax] > 0 ? 1 : -1);
    face[ax] = dir[ax] > 0 ? m + 1 : m;  // the face that axis crosses next
  }
  auto is_occ = [&](const int64_t c[3]) {
    return occupied(int32_t(c[0]), int32_t(c[1]), int32_t(c[2]));
  };
  RayHit r;
  if (is_occ(cell)) {
    r.hit = true;
    r.cell = {int32_t(cell[0]), int32_t(cell[1]), int32_t(cell[2])};
    r.t = 0;
    return r;
  }
  // Every crossing advances one axis by one cell, at most |d| / h + 1 times
  // per axis; the bound adds 8, far above the rounding of the product with
  // one reciprocal (a division is the dear part of a short walk).
  const int64_t max_events = int64_t((std::fabs(d[0]) + std::fabs(d[1]) + std::fabs(d[2])) * (1.0 / h)) + 8;
  // Per axis, for its next face: the face's coordinate, whether the segment
  // reaches the cell beyond it and the fraction at which it meets the face.
  // They change only when the axis crosses, so they are kept between events
  // (the same values the loop would compute afresh).
  double fc[3] = {0, 0, 0}, traw[3] = {0, 0, 0};
  bool reachable[3] = {false, false, false};
  auto next_face = [&](int ax) {
    if (dir[ax] == 0) return;
    const double f = double(face[ax]) * h;
    fc[ax] = f;
    // Rising: the next cell begins on the face, so an end point on the
    // face reaches it. Falling: the next cell begins just past the face.
    reachable[ax] = dir[ax] > 0 ? (b[ax] >= f - tol) : (b[ax] < f - tol);
    if (reachable[ax]) traw[ax] = (f - a[ax]) / d[ax];
  };
  for (int ax = 0; ax < 3; ++ax) next_face(ax);
  double t = 0;
  for (int64_t ev = 0; ev < max_events; ++ev) {
    double tn[3] = {0, 0, 0};
    double tmin = INFINITY;
    for (int ax = 0; ax < 3; ++ax) {
      if (!reachable[ax]) continue;
      tn[ax] = traw[ax] < t ? t : traw[ax];
      if (tn[ax] < tmin) tmin = tn[ax];
    }
    if (tmin == INFINITY) break;
    if (tmin > 1) tmin = 1;
    bool cross[3] = {false, false, false};
    bool rising = false, falling = false;
    for (int ax = 0; ax < 3; ++ax) {
      if (!reachable[ax]) continue;
      const double x = a[ax] + tmin * d[ax];
      if (tn[ax] == tmin || std::fabs(x - fc[ax]) <= tol) {
        cross[ax] = true;
        (dir[ax] > 0 ? rising : falling) = true;
      }
    }
    t = tmin;
    if (rising && falling) {
      // The crossing point's own cell: rising axes advanced, falling not yet.
      int64_t mid[3] = {cell[0], cell[1], cell[2]};
      for (int ax = 0; ax < 3; ++ax)
        if (cross[ax] && dir[ax] > 0) mid[ax] += 1;
      if (is_occ(mid)) {
        r.hit = true;
        r.cell = {int32_t(mid[0]), int32_t(mid[1]), int32_t(mid[2])};
        r.t = t;
        return r;
      }
    }
    for (int ax = 0; ax < 3; ++ax)
      if (cross[ax]) {
        cell[ax] += dir[ax];
        face[ax] += dir[ax];
        next_face(ax);
      }
    if (is_occ(cell)) {
      r.hit = true;
      r.cell = {int32_t(cell[0]), int32_t(cell[1]), int32_t(cell[2])};
      r.t = t;
      return r;
    }
  }
  return r;
}

}  // namespace graspmap
