// The probes of one candidate (spec section 5) as plain code over plain data:
// one source for the CPU fast path and the CUDA kernels (hd.hpp). Everything
// here takes views (pointers and sizes, no containers, no exceptions, no
// allocation), so the host's tests exercise exactly what the GPU runs.
//
// Region and body counts: per grid row (j, k) the centres inside each posed
// box form one interval [i0, i1] (box_row), counted with masked popcounts of
// the row's words; the body's intervals are united (each voxel once) and the
// region's subtracted. Jaw rays: the DDA walk of ray_walk.hpp.
#pragma once

#include <cmath>
#include <cstdint>

#include "graspmap/core/geometry.hpp"
#include "graspmap/grid.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/core/hd.hpp"
#include "graspmap/core/probe_terms.hpp"
#include "graspmap/plugin_abi.h"
#include "graspmap/ray_walk.hpp"
#include "graspmap/sparse_grid.hpp"

namespace graspmap {

// The axis-aligned index range of the voxel centres a posed box can contain.
struct IndexRange {
  int64_t lo[3], hi[3];
};

// What the box probes of some candidates touched (for `graspmap bench`;
// counted only when a ProbeStats is passed).
struct ProbeStats {
  uint64_t candidates = 0;
  uint64_t rows = 0;         // grid rows visited (j, k)
  uint64_t box_rows = 0;     // row intervals solved
  uint64_t tests = 0;        // exact membership tests (three slab comparisons each)
  uint64_t span_words = 0;   // 64-bit words popcounted
  uint64_t brick_queries = 0;
  uint64_t ray_cells = 0;    // lattice cells visited by jaw rays (one word read each)
  uint64_t surface_lookups = 0;  // hit cells looked up among the surface voxels
  uint64_t templated = 0;    // candidates whose boxes were counted through a SpanTemplate
};

GM_HD_INLINE ProbeTerms terms_of(const gm_probes& p) {
  return {p.region_total, p.region_occupied, p.collisions, p.rays,
          p.hits,         p.hits_left,       p.hits_right, p.hits_with_normal};
}
// The inverse, with the candidate's rays (null when it has none).
inline gm_probes probes_of(const ProbeTerms& t, const gm_ray* rays) {
  return {t.region_total, t.region_occupied, t.collisions, t.rays,
          t.hits,         t.hits_left,       t.hits_right, t.hits_with_normal,
          t.rays ? rays : nullptr};
}

// The gripper's boxes at one leaf, as plain data.
struct BoxSet {
  double leaf = 0, eps = 0;
  Box region;
  Box body[kMaxBodyBoxes];
  uint32_t nbody = 0;  // body boxes used (0 when collisions are not needed)
  // The jaws (set_jaws; the score floor's first body walk in
  // probe_boxes_core): bit b for a body box level with the region, and
  // whether those boxes pairwise share no centre.
  uint64_t jaws = 0;
  bool jaws_apart = false;
};

// Whether the boxes are apart by more than `gap` on some axis.
inline bool boxes_apart(const Box& a, const Box& b, double gap) {
  return a.hi.x + gap < b.lo.x || b.hi.x + gap < a.lo.x || a.hi.y + gap < b.lo.y || b.hi.y + gap < a.lo.y ||
         a.hi.z + gap < b.lo.z || b.hi.z + gap < a.lo.z;
}

// The jaws of `s`: the body boxes level with the region (their y range meets
// the region's open one), which lie in the material whenever the region
// does; apart when each pair is more than 4 eps apart (far above the
// membership test's rounding), so that no centre is in two of them.
inline void set_jaws(BoxSet& s) {
  s.jaws = 0;
  for (uint32_t b = 0; b < s.nbody; ++b)
    if (s.body[b].lo.y < s.region.hi.y && s.body[b].hi.y > s.region.lo.y) s.jaws |= uint64_t(1) << b;
  s.jaws_apart = true;
  for (uint32_t a = 0; a < s.nbody; ++a)
    for (uint32_t b = a + 1; b < s.nbody; ++b)
      if (((s.jaws >> a) & (s.jaws >> b) & 1u) && !boxes_apart(s.body[a], s.body[b], 4 * s.eps)) s.jaws_apart = false;
}

// The jaw-ray set-up: pair p starts at (-W/2, ray_y[p], ray_z[p]).
struct RaySet {
  double leaf = 0, width = 0;
  uint32_t pairs = 0;
  const double* ray_y = nullptr;
  const double* ray_z = nullptr;
  bool want_normals = false;
};

// The slot of `key` in a table of 2^(64 - shift) slots (Fibonacci hashing:
// the high bits of the product, which mix every bit of the key).
GM_HD_INLINE uint64_t surface_slot(uint64_t key, int shift) {
  return (key * 0x9E3779B97F4A7C15ull) >> shift;
}

// The surface voxels' sorted keys (GridShape::linear) and normals.
struct SurfaceView {
  const uint64_t* keys = nullptr;
  uint64_t count = 0;
  const Vec3* normals = nullptr;
  // Optional (SurfaceHash, surface_hash.hpp): an open-addressing table of
  // 2^(64 - slot_shift) slots, each 0 (empty) or a surface index + 1, probed
  // linearly from surface_slot(key). A jaw ray's hit lookup is then one or
  // two probes instead of a binary search over every key; the index found is
  // the same.
  const uint32_t* slots = nullptr;
  int slot_shift = 64;
  // Index of the surface voxel at (i, j, k) of a grid of shape `g`, or -1.
  GM_HD int64_t find(const GridShape& g, int32_t i, int32_t j, int32_t k) const {
    if (!g.in_bounds(i, j, k)) return -1;
    const uint64_t key = g.linear(i, j, k);
    if (slots) {
      const uint64_t mask = ~uint64_t(0) >> slot_shift;
      for (uint64_t q = surface_slot(key, slot_shift);; q = (q + 1) & mask) {
        const uint32_t e = slots[q];
        if (e == 0) return -1;
        if (keys[e - 1] == key) return int64_t(e - 1);
      }
    }
    uint64_t lo = 0, n = count;  // lower_bound
    while (n > 0) {
      const uint64_t half = n / 2;
      if (keys[lo + half] < key) {
        lo += half + 1;
        n -= half + 1;
      } else {
        n = half;
      }
    }
    return (lo < count && keys[lo] == key) ? int64_t(lo) : -1;
  }
};

// A coarse occupancy summary (BrickIndex, probes.hpp) as plain data: one
// inclusive prefix count per brick corner; any() is 8 lookups.
struct BrickView {
  Index3 min;
  int xs = 3, ys = 3;                 // log2 of the brick edge in x, and in y and z
  int64_t nx = 0, ny = 0, nz = 0;     // grid extent in voxels
  int64_t bx = 0, by = 0, bz = 0;     // bricks per axis
  const uint32_t* sat = nullptr;      // (bx+1)(by+1)(bz+1)
  GM_HD uint32_t at(int64_t x, int64_t y, int64_t z) const {
    return sat[(z * (by + 1) + y) * (bx + 1) + x];
  }
  // True when some voxel of [i0,i1] x [j0,j1] x [k0,k1] (world indices,
  // inclusive) may be occupied: "false" means none is.
  GM_HD bool any(int64_t i0, int64_t i1, int64_t j0, int64_t j1, int64_t k0, int64_t k1) const {
    if (!sat) return false;
    i0 = hd_max<int64_t>(i0 - min.i, 0);
    i1 = hd_min<int64_t>(i1 - min.i, nx - 1);
    j0 = hd_max<int64_t>(j0 - min.j, 0);
    j1 = hd_min<int64_t>(j1 - min.j, ny - 1);
    k0 = hd_max<int64_t>(k0 - min.k, 0);
    k1 = hd_min<int64_t>(k1 - min.k, nz - 1);
    if (i0 > i1 || j0 > j1 || k0 > k1) return false;
    const int64_t x0 = i0 >> xs, x1 = (i1 >> xs) + 1, y0 = j0 >> ys, y1 = (j1 >> ys) + 1,
                  z0 = k0 >> ys, z1 = (k1 >> ys) + 1;
    const int64_t n = int64_t(at(x1, y1, z1)) - at(x0, y1, z1) - at(x1, y0, z1) - at(x1, y1, z0) +
                      at(x0, y0, z1) + at(x0, y1, z0) + at(x1, y0, z0) - at(x0, y0, z0);
    return n != 0;
  }
};

// phi of spec section 5 in degrees: acos(min(1, |n . u|)).
GM_HD inline double contact_angle_deg(const Vec3& n, const Vec3& u) {
  double c = std::fabs(dot(n, u));
  return std::acos(c < 1.0 ? c : 1.0) * 180.0 / M_PI;
}

namespace probe_detail {

// voxel_centre's expression.
GM_HD_INLINE double centre_of(int64_t v, double h) { return (double(int32_t(v)) + 0.5) * h; }

// Floor of a finite x with |x| < 2^62, without a library call.
GM_HD_INLINE int64_t floor_i(double x) {
  int64_t t = int64_t(x);
  return double(t) > x ? t - 1 : t;
}

// Per candidate, the three local coordinates of a centre (i, j, k) are
//   c_s = (a_s.x * (qx - o.x) + a_s.y * (qy - o.y)) + a_s.z * (qz - o.z)
// for the frame axes a_0 = x, a_1 = y, a_2 = z: exactly local_coord's
// expression, so every comparison below is box_contains' own. The terms in
// qy and qz are the same for every box of the gripper, so they are computed
// once per row; a membership test at i is then one subtraction and three
// multiply-adds (without contraction). Each box keeps its faces widened by
// eps exactly as box_contains computes them (lo - eps, hi + eps).
struct FrameRows {
  double h = 0, ox = 0, oy = 0, oz = 0;
  double ax[3], ay[3], az[3];
  // 1 / (a_s.x * h); 0 for a "flat" slab: a_s.x == 0, or so small that its
  // root estimate would be too coarse to use (tol above 1/4 voxel). A flat
  // slab's test is made on the row's exact coordinates instead (box_row).
  double inv[3];
  bool any_flat = false;  // some slab is flat (the same for every box of the frame)
  double tol_max = 0;  // bound on |estimated root - true root| + rounding of the test, in voxels
  double off = 0; // o.x / h - 0.5
  // Per layer k: dz = qz - o.z; per row (j, k):
  double dz = 0;
  double Y[3] = {0, 0, 0}, Z[3] = {0, 0, 0}, C[3] = {0, 0, 0};
  int64_t cj = INT64_MIN;  // the row Y and C hold (set lazily: most rows need neither)
  uint64_t tests = 0;  // exact membership tests made (statistics)
  // `mag` bounds the magnitude of every coordinate the tests combine.
  GM_HD_INLINE void set_frame(const Frame& f, double leaf, double mag) {
    h = leaf;
    ox = f.o.x;
    oy = f.o.y;
    oz = f.o.z;
    const Vec3* a[3] = {&f.x, &f.y, &f.z};
    for (int s = 0; s < 3; ++s) {
      ax[s] = a[s]->x;
      ay[s] = a[s]->y;
      az[s] = a[s]->z;
      const double tol = ax[s] != 0.0 ? 1e-14 * mag / (std::fabs(ax[s]) * h) + 1e-9 : INFINITY;
      const bool flat = !(tol <= 0.25);
      inv[s] = flat ? 0.0 : 1.0 / (ax[s] * h);
      any_flat = any_flat || flat;
      if (!flat) tol_max = hd_max(tol_max, tol);
    }
    off = ox / h - 0.5;
  }
  GM_HD_INLINE void set_k(int64_t k) {
    const double qz = centre_of(k, h);
    dz = qz - oz;
    for (int s = 0; s < 3; ++s) Z[s] = az[s] * dz;
    cj = INT64_MIN;
  }
  GM_HD_INLINE void need_row(int64_t j) {
    if (cj != j) set_j(j);
  }
  GM_HD_INLINE void set_j(int64_t j) {
    cj = j;
    const double qy = centre_of(j, h);
    for (int s = 0; s < 3; ++s) {
      Y[s] = ay[s] * (qy - oy);
      C[s] = Y[s] + Z[s];
    }
  }
};

// No default member initialisers: probe_boxes_core keeps kMaxBodyBoxes of
// them on the stack and set() initialises the ones in use.
struct PosedBox {
  double L[3], H[3];  // faces widened by eps, as box_contains computes them
  IndexRange r;
  bool active;
  int64_t cur_kb;     // brick layer of the cached skip test
  bool column_any;
  // The rows of one layer the box can reach (slice_layer): a row's line
  // {(x, Y, Z)} meets the box iff the three slab intervals of x overlap, and
  // by Fourier-Motzkin iff for each pair (s, t) of slabs the x-free
  // combination d_t c_s - d_s c_t (d = the frame axes' x components) lies in
  // its range over the box: gl <= A Y + B Z <= gh. Per layer that bounds Y;
  // pairs with a small |A| give a loose bound and are left out. The bound
  // only narrows the rows visited (padded far above rounding): every row it
  // keeps is still solved exactly by box_row, so the counts cannot change.
  double jl0[3], jh0[3], jk[3];  // per pair, as row indices: [jl0 + k jk, jh0 + k jk]
  int64_t j0, j1;  // rows of the current layer
  // The slabs' roots as lines in the row indices: the lower root of slab s
  // on row (j, k) is lo0[s] + k dk[s] + j dj[s] (an index of i), the upper
  // hi0[s] + ...: box_row's estimates, expanded so that a row costs one
  // multiply-add per root. A flat slab (FrameRows::inv) has no root (-inf /
  // +inf) and is tested on the row's exact coordinates instead (box_row).
  double lo0[3], hi0[3], dj[3], dk[3];
  double klo[3], khi[3];  // per layer: lo0 + k dk
  RowSpanMask xm;         // a body box's x range r.lo[0]..r.hi[0] in a row (BoxWalk::place_body)
  GM_HD_INLINE void set(const Box& b, double eps) {
    active = true;
    j0 = 0;
    j1 = -1;
    for (int q = 0; q < 3; ++q) klo[q] = khi[q] = 0;  // set_layer sets them before any use
    cur_kb = INT64_MIN;
    column_any = true;
    L[0] = b.lo.x - eps;
    L[1] = b.lo.y - eps;
    L[2] = b.lo.z - eps;
    H[0] = b.hi.x + eps;
    H[1] = b.hi.y + eps;
    H[2] = b.hi.z + eps;
  }
  GM_HD_INLINE void set_slices(const FrameRows& c) {
    constexpr int ps[3] = {0, 0, 1}, pt[3] = {1, 2, 2};
    for (int q = 0; q < 3; ++q) {
      const int s = ps[q], t = pt[q];
      const double ds = c.ax[s], dt = c.ax[t];
      const double A = dt * c.ay[s] - ds * c.ay[t], B = dt * c.az[s] - ds * c.az[t];
      if (!(std::fabs(A) >= 1e-3)) {
        jl0[q] = -INFINITY;
        jh0[q] = INFINITY;
        jk[q] = 0;
        continue;
      }
      const double gl = (dt >= 0 ? dt * L[s] : dt * H[s]) - (ds >= 0 ? ds * H[t] : ds * L[t]);
      const double gh = (dt >= 0 ? dt * H[s] : dt * L[s]) - (ds >= 0 ? ds * L[t] : ds * H[t]);
      // Y = (g - B dz) / A with dz = (k + 1/2) h - o.z, as a row index
      // (y / h - 1/2, y = Y + o.y): a line in k.
      const double ia = 1.0 / A, ih = 1.0 / c.h;
      const double zb = B * ia * (c.oz - 0.5 * c.h) + c.oy;
      const double u = (gl * ia + zb) * ih - 0.5, v = (gh * ia + zb) * ih - 0.5;
      jl0[q] = ia > 0 ? u : v;
      jh0[q] = ia > 0 ? v : u;
      jk[q] = -B * ia;
    }
  }
  // Everything the row walk needs of the box in frame c: set_slices and
  // set_lines.
  GM_HD_INLINE void set_rows(const FrameRows& c) {
    set_slices(c);
    set_lines(c);
  }
  GM_HD_INLINE void set_lines(const FrameRows& c) {
    for (int s = 0; s < 3; ++s) {
      if (c.inv[s] == 0.0) {
        lo0[s] = -INFINITY;
        hi0[s] = INFINITY;
        dj[s] = dk[s] = 0;
        continue;
      }
      // (F - C) inv + off with C = a.y (qy - o.y) + a.z (qz - o.z),
      // qy = (j + 1/2) h: linear in j and k.
      const double base = c.ay[s] * (c.oy - 0.5 * c.h) + c.az[s] * (c.oz - 0.5 * c.h);
      const double tl = (L[s] + base) * c.inv[s] + c.off, th = (H[s] + base) * c.inv[s] + c.off;
      lo0[s] = c.ax[s] > 0 ? tl : th;
      hi0[s] = c.ax[s] > 0 ? th : tl;
      dj[s] = -c.ay[s] * c.h * c.inv[s];
      dk[s] = -c.az[s] * c.h * c.inv[s];
    }
  }
  GM_HD_INLINE void set_layer(int64_t k) {
    const double fk = double(k);
    for (int s = 0; s < 3; ++s) {
      klo[s] = lo0[s] + fk * dk[s];
      khi[s] = hi0[s] + fk * dk[s];
    }
  }
  // Rows [j0, j1] of layer k: the tight range r.lo[1]..r.hi[1] narrowed by
  // the pair bounds, padded by `pad` voxels.
  GM_HD_INLINE void slice_layer(int64_t k, double pad) {
    const double fk = double(k);
    double ylo = double(r.lo[1]) - 1, yhi = double(r.hi[1]) + 1;
    for (int q = 0; q < 3; ++q) {
      const double u = jl0[q] + fk * jk[q], v = jh0[q] + fk * jk[q];
      ylo = u > ylo ? u : ylo;
      yhi = v < yhi ? v : yhi;
    }
    j0 = hd_max(r.lo[1], -floor_i(pad - ylo));
    j1 = hd_min(r.hi[1], floor_i(yhi + pad));
  }
};

enum : int { kInside = 0, kUp = 1, kDown = 2, kEmpty = 3 };

// Where centre i of the current row stands against box b.
GM_HD_INLINE int classify(FrameRows& c, const PosedBox& b, int64_t i) {
  const double dx = centre_of(i, c.h) - c.ox;
  ++c.tests;
  int up = 0, down = 0;
  for (int s = 0; s < 3; ++s) {
    const double v = (c.ax[s] * dx + c.Y[s]) + c.Z[s];
    if (v < b.L[s]) {
      if (c.ax[s] > 0) up = 1;
      else if (c.ax[s] < 0) down = 1;
      else return kEmpty;
    } else if (v > b.H[s]) {
      if (c.ax[s] > 0) down = 1;
      else if (c.ax[s] < 0) up = 1;
      else return kEmpty;
    }
  }
  if (up & down) return kEmpty;
  return up ? kUp : (down ? kDown : kInside);
}

// The centres of the current row inside b, searched within [lo, hi].
//
// Shortcut without any membership test. A slab's comparison at centre i is
// decided by the real geometry whenever i lies farther than tol (in voxels)
// from the slab's real root: the test's rounding error (8 roundings of
// values below `mag`, < 1e-15 mag) and the estimate's error are both far
// below 1e-14 mag / (|a.x| h). The interval's true lower end is the first
// integer above the largest lower root (ceil is monotone, so only the
// largest one matters, and the max of estimates is within the largest error
// of the max of roots); likewise the upper end. So when the largest lower
// and the smallest upper estimate (where they fall inside [lo - 1, hi + 1])
// both sit farther than the largest tol from an integer, the interval is
// [ceil(max lower), floor(min upper)] clipped to [lo, hi], exactly.
// Otherwise (faces on lattice centres; a flat slab whose face falls inside
// [lo, hi], the others being tested at the range's two ends) the exact walk below
// settles it with box_contains' comparisons: a failed test says, per failing
// slab, on which side of i the slab's passing set lies (each slab's
// coordinate is monotone in i), so the walk knows which way to go, and a row
// is proven empty as soon as two slabs point in opposite directions. No
// estimate error can change the result; it only costs steps.
//
// Row j of the current layer (fj = double(j)); the estimates come from the
// box's root lines (set_lines, set_layer).
GM_HD_INLINE bool box_row(FrameRows& c, const PosedBox& b, double fj, int64_t j, int64_t lo, int64_t hi,
                          int64_t& i0, int64_t& i1) {
  if (lo > hi) return false;
  bool crossing = false;  // a flat slab's face falls inside [lo, hi]: only the walk settles it
  if (c.any_flat) {
    c.need_row(j);
    for (int s = 0; s < 3; ++s) {
      if (c.inv[s] != 0.0) continue;
      if (c.ax[s] == 0.0) {
        // The coordinate is C_s = Y_s + Z_s at every i, exactly as the test
        // computes it ((0*dx + Y) + Z).
        if (c.C[s] < b.L[s] || c.C[s] > b.H[s]) return false;
        continue;
      }
      // A tiny slope: the test's value (classify's expression) is monotone
      // in i, so its two ends bound it on the whole range.
      const double v0 = (c.ax[s] * (centre_of(lo, c.h) - c.ox) + c.Y[s]) + c.Z[s];
      const double v1 = (c.ax[s] * (centre_of(hi, c.h) - c.ox) + c.Y[s]) + c.Z[s];
      const double mn = c.ax[s] > 0 ? v0 : v1, mx = c.ax[s] > 0 ? v1 : v0;
      if (mx < b.L[s] || mn > b.H[s]) return false;
      if (mn < b.L[s] || mx > b.H[s]) crossing = true;
    }
  }
  // Largest lower root, smallest upper root.
  double rl = b.klo[0] + fj * b.dj[0], ru = b.khi[0] + fj * b.dj[0];
  for (int s = 1; s < 3; ++s) {
    const double a = b.klo[s] + fj * b.dj[s], z = b.khi[s] + fj * b.dj[s];
    rl = a > rl ? a : rl;
    ru = z < ru ? z : ru;
  }
  const double flo = double(lo), fhi = double(hi);
  if (!crossing) {
    if (rl > ru + 1) return false;  // beyond any rounding (tol_max <= 1/4): empty
    bool safe = true;
    int64_t a = lo, z = hi;
    if (rl > flo - 1) {
      if (rl < fhi + 1) {
        const int64_t f = floor_i(rl);
        const double fr = rl - double(f);
        safe = fr > c.tol_max && fr < 1 - c.tol_max;
        a = hd_max(lo, f + 1);
      } else {
        return false;  // every centre of the range lies below the lower root
      }
    } else if (!(rl == rl)) {
      safe = false;
    }
    if (safe) {
      if (ru < fhi + 1) {
        if (ru > flo - 1) {
          const int64_t f = floor_i(ru);
          const double fr = ru - double(f);
          safe = fr > c.tol_max && fr < 1 - c.tol_max;
          z = hd_min(hi, f);
        } else {
          return false;
        }
      } else if (!(ru == ru)) {
        safe = false;
      }
    }
    if (safe) {
      i0 = a;
      i1 = z;
      return a <= z;
    }
  }
  c.need_row(j);  // the exact walk tests on the row's coordinates
  double elo = rl > flo ? rl : flo, ehi = ru < fhi ? ru : fhi;
  // Estimates as indices inside [lo, hi] (NaN and infinities clamp; elo
  // never falls below lo nor ehi above hi). Truncation instead of
  // ceil/floor: they are library calls without SSE4.1, and an estimate
  // needs no exact rounding.
  int64_t i = elo < double(hi) ? int64_t(elo) : hi;
  if (double(i) < elo && i < hi) ++i;
  int64_t e1 = ehi > double(lo) ? int64_t(ehi) : lo;
  int dir = 0;
  for (;;) {
    const int cl = classify(c, b, i);
    if (cl == kInside) break;
    if (cl == kEmpty) return false;
    const int d = cl == kUp ? 1 : -1;
    if (dir != 0 && d != dir) return false;  // passed between two failing sides: empty
    dir = d;
    i += d;
    if (i < lo || i > hi) return false;
  }
  // i is inside; the set is an interval.
  int64_t a = i, z = i;
  if (dir != 1)  // walking up from outside settled the lower end already
    while (a > lo && classify(c, b, a - 1) == kInside) --a;
  if (dir != -1) {
    z = e1 < i ? i : e1;
    if (z == i || classify(c, b, z) == kInside) {
      while (z < hi && classify(c, b, z + 1) == kInside) ++z;
    } else {
      do --z;
      while (classify(c, b, z) != kInside);  // stops at i at the latest
    }
  }
  i0 = a;
  i1 = z;
  return true;
}

struct Span {
  int64_t a, c;
};

// The index range of the centres a posed box can hold, tight: padded by
// `slack` voxels (far above the rounding of the corners, far below a voxel).
// Every centre inside the box lies inside it, so every path counts the same
// centres.
GM_HD_INLINE IndexRange tight_index_range(const Box& b, const Frame& f, double h, double eps,
                                          double slack) {
  IndexRange r;
  // The extent of the posed box per world axis: centre +- half-extent, from
  // |axis components| (equal to the corners' min and max up to rounding,
  // which the slack covers).
  const double cx = 0.5 * (b.lo.x + b.hi.x), cy = 0.5 * (b.lo.y + b.hi.y), cz = 0.5 * (b.lo.z + b.hi.z);
  const double ex = 0.5 * (b.hi.x - b.lo.x) + eps, ey = 0.5 * (b.hi.y - b.lo.y) + eps,
               ez = 0.5 * (b.hi.z - b.lo.z) + eps;
  const double ctr[3] = {f.o.x + f.x.x * cx + f.y.x * cy + f.z.x * cz, f.o.y + f.x.y * cx + f.y.y * cy + f.z.y * cz,
                         f.o.z + f.x.z * cx + f.y.z * cy + f.z.z * cz};
  const double ext[3] = {std::fabs(f.x.x) * ex + std::fabs(f.y.x) * ey + std::fabs(f.z.x) * ez,
                         std::fabs(f.x.y) * ex + std::fabs(f.y.y) * ey + std::fabs(f.z.y) * ez,
                         std::fabs(f.x.z) * ex + std::fabs(f.y.z) * ey + std::fabs(f.z.z) * ez};
  for (int a = 0; a < 3; ++a) {
    const double lo = ctr[a] - ext[a], hi = ctr[a] + ext[a];
    r.lo[a] = -floor_i(-(lo / h - 0.5 - slack));  // ceil
    r.hi[a] = floor_i(hi / h - 0.5 + slack);
  }
  return r;
}

// Box b posed by f, its faces widened by eps and its index range tight
// (tight_index_range, with the slack for coordinates up to `mag`).
GM_HD_INLINE void place_box(PosedBox& p, const Box& b, const Frame& f, double h, double eps, double mag) {
  p.set(b, eps);
  p.r = tight_index_range(b, f, h, eps, 1e-12 * mag / h + 1e-6);
}

// Words a span count reads (for the statistics).
GM_HD_INLINE uint64_t span_words(int64_t mini, int64_t nx, int64_t i0, int64_t i1) {
  int64_t a = hd_max<int64_t>(i0 - mini, 0), b = hd_min<int64_t>(i1 - mini, nx - 1);
  return a > b ? 0 : uint64_t((b >> 6) - (a >> 6) + 1);
}

GM_HD_INLINE double box_reach(const Box& b) {
  return hd_max(std::fabs(b.lo.x), std::fabs(b.hi.x)) + hd_max(std::fabs(b.lo.y), std::fabs(b.hi.y)) +
         hd_max(std::fabs(b.lo.z), std::fabs(b.hi.z));
}

// A bound on every coordinate magnitude the tests combine: |o| plus twice
// the farthest box corner (`corner`, box_reach) plus a few voxels of
// index-range padding.
GM_HD_INLINE double coordinate_bound(const Frame& f, double corner, double h) {
  return std::fabs(f.o.x) + std::fabs(f.o.y) + std::fabs(f.o.z) + 2 * corner + 8 * h;
}

// Row bounds of a layer (slice_layer) are padded by this many voxels: the
// rounding of the bounds and of the membership test, far below a voxel.
GM_HD_INLINE double row_pad(double mag, double h) { return 1e-9 * mag / h + 1e-6; }

// The box terms of a candidate, however they were counted.
GM_HD_INLINE void set_box_terms(gm_probes& out, uint32_t total, uint32_t occupied, uint32_t collisions) {
  out.region_total = total;
  out.region_occupied = occupied;
  out.collisions = collisions;
}

}  // namespace probe_detail

// No cap on the collisions: every term is counted (the GPU's kernels, and
// every caller that needs the terms themselves).
struct NoCollisionCap {
  static constexpr bool kActive = false;
  GM_HD_INLINE uint32_t operator()(uint32_t, uint32_t) const { return UINT32_MAX; }
};

namespace probe_detail {

// One candidate's box counts (probe_boxes_core) in its phases: the set-up
// (the frame's row arithmetic, the region posed), the body boxes posed
// (place_body), and walks over layers and rows (walk) that count the region
// and the collisions. Every member is inlined into probe_boxes_core, so the
// phases compile to the one function they were written as.
template <class G>
struct BoxWalk {
  using Row = typename G::Row;
  static constexpr int kB = 3;  // brick layers of 8 (BrickIndex::kShift)
  const G& g;
  const BoxSet& bs;
  const Frame& f;
  const BrickView* bricks;
  ProbeStats* st;
  uint64_t free_body;
  int64_t gmi, gnx;
  double h, eps, mag, pad;
  uint32_t nb;
  FrameRows fr;
  PosedBox reg;
  PosedBox bx[kMaxBodyBoxes];
  uint32_t total = 0, occ = 0, coll = 0;
  uint64_t words = 0, rows = 0, box_rows = 0, queries = 0;

  GM_HD_INLINE BoxWalk(const G& grid, const BoxSet& boxes, const Frame& frame, const BrickView* brick_view,
                       ProbeStats* stats, uint64_t free)
      : g(grid), bs(boxes), f(frame), bricks(brick_view), st(stats), free_body(free) {
    gmi = g.shape().min.i;
    gnx = g.shape().nx;
    h = bs.leaf;
    eps = bs.eps;
    nb = bs.nbody;
    // A bound on every coordinate magnitude the tests combine: |o| plus twice
    // the farthest box corner plus a few voxels of index-range padding.
    double corner = box_reach(bs.region);
    for (uint32_t b = 0; b < nb; ++b) corner = hd_max(corner, box_reach(bs.body[b]));
    mag = coordinate_bound(f, corner, h);
    fr.set_frame(f, h, mag);
    place_box(reg, bs.region, f, h, eps, mag);
    reg.set_rows(fr);
    pad = row_pad(mag, h);
  }

  // The body boxes of `mask` that can meet an occupied voxel at all, posed;
  // `all` grows to their rows.
  GM_HD_INLINE void place_body(IndexRange& all, uint64_t mask, bool use_bricks = true) {
    for (uint32_t b = 0; b < nb; ++b) {
      if (!((mask >> b) & 1u)) continue;
      PosedBox& p = bx[b];
      place_box(p, bs.body[b], f, h, eps, mag);
      p.active = !((free_body >> b) & 1u);
      if (p.active && bricks && use_bricks) {
        ++queries;
        p.active = bricks->any(p.r.lo[0], p.r.hi[0], p.r.lo[1], p.r.hi[1], p.r.lo[2], p.r.hi[2]);
      }
      if (!p.active) continue;
      p.set_rows(fr);
      p.xm = row_span_mask(gmi, gnx, p.r.lo[0], p.r.hi[0]);
      for (int a = 0; a < 3; ++a) {
        all.lo[a] = hd_min(all.lo[a], p.r.lo[a]);
        all.hi[a] = hd_max(all.hi[a], p.r.hi[a]);
      }
    }
  }

  // The body boxes of `use` that hold layer k and whose brick layer (8
  // values of k) meets an occupied brick, into act[0, returned), sorted by
  // their first row; [j0, j1] grows to their rows.
  GM_HD_INLINE uint32_t layer_boxes(int64_t k, uint64_t use, bool use_bricks, uint8_t* act, int64_t& j0, int64_t& j1,
                                    uint64_t& w_queries) {
    const Index3 gmin = g.shape().min;
    const int64_t kb = (k - gmin.k) >> kB;
    uint32_t na = 0;
    for (uint32_t b = 0; b < nb; ++b) {
      PosedBox& p = bx[b];
      if (!((use >> b) & 1u) || !p.active || k < p.r.lo[2] || k > p.r.hi[2]) continue;
      if (bricks && use_bricks) {
        if (kb != p.cur_kb) {
          p.cur_kb = kb;
          const int64_t bk0 = gmin.k + (kb << kB);
          ++w_queries;
          p.column_any = bricks->any(p.r.lo[0], p.r.hi[0], p.r.lo[1], p.r.hi[1], hd_max(p.r.lo[2], bk0),
                                     hd_min(p.r.hi[2], bk0 + (1 << kB) - 1));
        }
        if (!p.column_any) continue;
      }
      p.slice_layer(k, pad);
      if (p.j0 > p.j1) continue;
      p.set_layer(k);
      // Kept sorted by the first row (insertion; na is small), so that the
      // row walk takes boxes in as their rows begin.
      uint32_t t = na++;
      for (; t > 0 && bx[act[t - 1]].j0 > p.j0; --t) act[t] = act[t - 1];
      act[t] = uint8_t(b);
      j0 = hd_min(j0, p.j0);
      j1 = hd_max(j1, p.j1);
    }
    return na;
  }

  // Occupied centres of row `row` among [a, c] (for the statistics, the
  // words it reads into w_words).
  GM_HD_INLINE uint64_t count_span(const Row& row, int64_t a, int64_t c, uint64_t& w_words) const {
    if (st) w_words += span_words(gmi, gnx, a, c);
    return count_row_span(row, gmi, gnx, a, c);
  }

  // The occupied centres of the union of the body intervals iv[0, n) (each
  // voxel once) outside the region's interval [r0, r1] (empty: r0 > r1).
  GM_HD_INLINE uint32_t union_outside(const Row& row, Span* iv, uint32_t n, int64_t r0, int64_t r1,
                                      uint64_t& w_words) const {
    for (uint32_t q = 1; q < n; ++q)  // insertion sort by start: n is small
      for (uint32_t t = q; t > 0 && iv[t].a < iv[t - 1].a; --t) {
        const Span tmp = iv[t];
        iv[t] = iv[t - 1];
        iv[t - 1] = tmp;
      }
    auto count = [&](int64_t a, int64_t c) GM_LAMBDA_INLINE {
      if (r0 <= r1) {  // subtract [r0, r1]
        uint64_t m = 0;
        if (a < r0) m += count_span(row, a, hd_min(c, r0 - 1), w_words);
        if (c > r1) m += count_span(row, hd_max(a, r1 + 1), c, w_words);
        return m;
      }
      return count_span(row, a, c, w_words);
    };
    uint32_t sum = 0;
    int64_t ca = iv[0].a, cc = iv[0].c;
    for (uint32_t q = 1; q < n; ++q) {
      if (iv[q].a <= cc + 1) {
        cc = hd_max(cc, iv[q].c);
      } else {
        sum += uint32_t(count(ca, cc));
        ca = iv[q].a;
        cc = iv[q].c;
      }
    }
    return sum + uint32_t(count(ca, cc));
  }

  // One walk over the layers of `all`: the region's counts when
  // `count_region`, the collisions of the body boxes of `use`, each voxel
  // once, less the region's (the region's interval then only where a body
  // interval needs it), stopping once they reach `cap`. The counts are the
  // walk's locals (kept in registers; written back once).
  GM_HD_INLINE void walk(const IndexRange& all, bool count_region, uint64_t use, uint32_t cap,
                         bool use_bricks = true) {
    const Index3 gmin = g.shape().min;
    const int64_t gny = g.shape().ny, gnz = g.shape().nz;
    Span iv[kMaxBodyBoxes];
    uint32_t w_total = 0, w_occ = 0, w_coll = coll;
    uint64_t w_words = 0, w_rows = 0, w_box_rows = 0, w_queries = 0;
    for (int64_t k = all.lo[2]; k <= all.hi[2]; ++k) {
      fr.set_k(k);
      // The j-range this layer needs: the union over the boxes that hold k.
      int64_t j0 = INT64_MAX, j1 = INT64_MIN;
      const bool reg_k = k >= reg.r.lo[2] && k <= reg.r.hi[2];
      if (reg_k) {
        reg.slice_layer(k, pad);
        reg.set_layer(k);
        if (count_region) {
          j0 = reg.j0;
          j1 = reg.j1;
        }
      }
      uint8_t act[kMaxBodyBoxes];
      const uint32_t na = layer_boxes(k, use, use_bricks, act, j0, j1, w_queries);
      if (j0 > j1) continue;
      const int64_t dk = k - gmin.k;
      const bool dk_ok = dk >= 0 && dk < gnz;
      const typename G::Layer layer = dk_ok ? g.layer_local(dk) : typename G::Layer{};
      uint64_t live = 0;  // bit q: act[q]'s rows have begun (and perhaps ended: dropped when met)
      uint32_t next = 0;
      for (int64_t j = j0; j <= j1; ++j) {
        ++w_rows;
        while (next < na && bx[act[next]].j0 <= j) live |= uint64_t(1) << next++;
        const int64_t dj = j - gmin.j;
        const Row row = (dj >= 0 && dj < gny && dk_ok) ? g.row_in_layer(layer, dj) : Row{};
        const bool in_reg = reg_k && j >= reg.j0 && j <= reg.j1;
        // Body intervals first: a row none of them needs costs no set-up.
        uint32_t n = 0;
        const double fj = double(j);
        if (live && row) {
          for (uint64_t m = live; m; m &= m - 1) {
            const int q = lowest_bit(m);
            PosedBox& p = bx[act[q]];
            if (j > p.j1) {
              live &= ~(uint64_t(1) << q);
              continue;
            }
            // Cheapest first: no occupied voxel over the box's x range.
            if (st) w_words += span_words(gmi, gnx, p.r.lo[0], p.r.hi[0]);
            if (!row_any(row, p.xm)) continue;
            int64_t a, c;
            ++w_box_rows;
            if (box_row(fr, p, fj, j, p.r.lo[0], p.r.hi[0], a, c)) iv[n++] = {a, c};
          }
        }
        if (n == 0 && !count_region) continue;
        int64_t r0 = 1, r1 = 0;
        if (in_reg) {
          ++w_box_rows;
          if (box_row(fr, reg, fj, j, reg.r.lo[0], reg.r.hi[0], r0, r1)) {
            if (count_region) {
              w_total += uint32_t(r1 - r0 + 1);
              w_occ += uint32_t(count_span(row, r0, r1, w_words));
            }
          } else {
            r0 = 1;
            r1 = 0;
          }
        }
        if (n == 0) continue;
        w_coll += union_outside(row, iv, n, r0, r1, w_words);
        if (w_coll >= cap) goto done;
      }
    }
  done:
    total += w_total;
    occ += w_occ;
    coll = w_coll;
    words += w_words;
    rows += w_rows;
    box_rows += w_box_rows;
    queries += w_queries;
  }

  // With a cap: the region first (its counts give the cap), then the jaws
  // (BoxSet::jaws): their collisions alone, each voxel once, are a lower
  // bound of the body's and settle most candidates (measured on the
  // satellite: fewer instructions than all boxes at once, or than the jaws
  // and the boxes touching the region). If they do not, the whole body is
  // counted afresh, up to the cap.
  template <class Cap>
  GM_HD_INLINE uint32_t count_to_cap(uint64_t every, const Cap& cap_of) {
    walk(reg.r, true, 0, UINT32_MAX);
    const uint32_t cap = cap_of(total, occ);
    if (nb == 0 || cap == 0) return cap;
    const uint64_t jaws = bs.jaws & every;
    IndexRange all;
    for (int a = 0; a < 3; ++a) {
      all.lo[a] = INT64_MAX;
      all.hi[a] = INT64_MIN;
    }
    if (jaws != 0 && jaws != every) {
      // Jaws apart are walked one by one, so that the first one alone can
      // settle; overlapping ones together, each voxel once. Their brick
      // tests are left out: they lie in the material as often as the region
      // does.
      auto walk_jaws = [&](uint64_t mask) GM_LAMBDA_INLINE {
        IndexRange jr = all;
        place_body(jr, mask, false);
        walk(jr, false, mask, cap, false);
      };
      if (bs.jaws_apart) {
        for (uint64_t m = jaws; m && coll < cap; m &= m - 1) walk_jaws(uint64_t(1) << lowest_bit(m));
      } else {
        walk_jaws(jaws);
      }
      if (coll >= cap) return cap;
      coll = 0;
    }
    place_body(all, every);
    walk(all, false, every, cap);
    return cap;
  }

  // The terms into `out`, and what the walks touched into the statistics.
  GM_HD_INLINE void finish(gm_probes& out) const {
    set_box_terms(out, total, occ, coll);
    if (st) {
      st->rows += rows;
      st->box_rows += box_rows;
      st->tests += fr.tests;
      st->span_words += words;
      st->brick_queries += queries;
    }
  }
};

}  // namespace probe_detail

// region_total, region_occupied and collisions of one pose over a grid view
// (DenseGridView, SparseGridView, or the grids themselves on the host).
// `bricks` (optional, built from the same grid) lets body boxes that hang in
// free space be skipped; every term is identical with or without it.
//
// `free_body` (bit b: body box b holds no occupied centre in this pose, as
// proven by box_has_occupied on a box around it) lets those boxes be left
// out; as with the bricks, every term is identical.
//
// `cap_of` (Cap::kActive, host only: ScoreFloor): the region is counted
// first, then the body rows until the collisions reach cap_of(total,
// occupied), where every selected score is settled; the collisions are then
// that count or a little more, not all of them. Returns the cap (UINT32_MAX
// without one): `out.collisions >= cap` says the count stopped there.
template <class G, class Cap = NoCollisionCap>
GM_HD_INLINE uint32_t probe_boxes_core(const G& g, const BoxSet& bs, const Frame& f, gm_probes& out,
                                       const BrickView* bricks, ProbeStats* st, uint64_t free_body = 0,
                                       Cap cap_of = Cap{}) {
  probe_detail::BoxWalk<G> w(g, bs, f, bricks, st, free_body);
  const uint64_t every = bs.nbody >= 64 ? ~uint64_t(0) : (uint64_t(1) << bs.nbody) - 1;
  uint32_t cap = UINT32_MAX;
  if constexpr (!Cap::kActive) {
    IndexRange all = w.reg.r;
    w.place_body(all, every);
    w.walk(all, true, every, UINT32_MAX);
  } else {
    cap = w.count_to_cap(every, cap_of);
  }
  w.finish(out);
  return cap;
}

// Whether some occupied voxel's centre lies inside box b posed by f (the
// spec's test, eps on every face): the row walk of probe_boxes_core for one
// box, stopping at the first occupied centre.
template <class G>
GM_HD_INLINE bool box_has_occupied(const G& g, const Box& b, double h, double eps, const Frame& f,
                                   const BrickView* bricks) {
  using namespace probe_detail;
  using Row = typename G::Row;
  const GridShape& sh = g.shape();
  const double mag = coordinate_bound(f, box_reach(b), h);
  FrameRows fr;
  fr.set_frame(f, h, mag);
  PosedBox p;
  place_box(p, b, f, h, eps, mag);
  if (bricks && !bricks->any(p.r.lo[0], p.r.hi[0], p.r.lo[1], p.r.hi[1], p.r.lo[2], p.r.hi[2])) return false;
  p.set_rows(fr);
  const double pad = row_pad(mag, h);
  const int64_t lo = p.r.lo[0], hi = p.r.hi[0];
  const RowSpanMask xm = row_span_mask(sh.min.i, sh.nx, lo, hi);
  for (int64_t k = hd_max<int64_t>(p.r.lo[2], sh.min.k); k <= hd_min<int64_t>(p.r.hi[2], sh.min.k + sh.nz - 1); ++k) {
    fr.set_k(k);
    p.slice_layer(k, pad);
    p.set_layer(k);
    const typename G::Layer layer = g.layer_local(k - sh.min.k);
    for (int64_t j = hd_max<int64_t>(p.j0, sh.min.j); j <= hd_min<int64_t>(p.j1, sh.min.j + sh.ny - 1); ++j) {
      const Row row = g.row_in_layer(layer, j - sh.min.j);
      if (!row_any(row, xm)) continue;
      int64_t a, c;
      if (box_row(fr, p, double(j), j, lo, hi, a, c) && count_row_span(row, sh.min.i, sh.nx, a, c) > 0)
        return true;
    }
  }
  return false;
}

// A box holding box b at every roll about the frame's y axis (the rolls of
// one voxel share the origin and y: pose.hpp), for box_has_occupied with the
// roll-0 frame: |x|, |z| up to b's farthest corner from the y axis, widened
// by `margin` (far above the frames' rounding, which is the only thing that
// separates a centre inside b at roll k from one inside this box).
GM_HD_INLINE Box roll_envelope(const Box& b, double margin) {
  double r2 = 0;
  const double xs[2] = {b.lo.x, b.hi.x}, zs[2] = {b.lo.z, b.hi.z};
  for (double x : xs)
    for (double z : zs) r2 = hd_max(r2, x * x + z * z);
  const double r = std::sqrt(r2) + margin;
  return Box{{-r, b.lo.y - margin, -r}, {r, b.hi.y + margin, r}};
}

// The jaw rays of one pose, through `occupied` (an accessor of the grid, or
// an octree search on the reference path); `shape` is the surface keys' grid.
// Fills the ray terms of `out` and the 2P entries of `rays`.
template <class Occupied>
GM_HD inline void probe_rays_core(const SurfaceView& s, const GridShape& shape, const RaySet& rs,
                                  const Frame& f, Occupied&& occupied, gm_probes& out, gm_ray* rays) {
  const uint32_t P = rs.pairs;
  const double W = rs.width;
  out.rays = 2 * P;
  out.hits = out.hits_left = out.hits_right = out.hits_with_normal = 0;
  out.ray = rays;
  for (uint32_t p = 0; p < P; ++p) {
    const double yb = rs.ray_y[p], zc = rs.ray_z[p];
    const Vec3 L = frame_point(f, -W / 2, yb, zc), R = frame_point(f, W / 2, yb, zc);
    for (int side = 0; side < 2; ++side) {
      gm_ray& r = rays[2 * p + side];
      r = gm_ray{};
      RayHit hit = side == 0 ? walk_segment(L, R, rs.leaf, occupied) : walk_segment(R, L, rs.leaf, occupied);
      if (!hit.hit) continue;
      r.hit = 1;
      double depth = hit.t * W;
      r.depth = depth < 0 ? 0 : (depth > W ? W : depth);
      ++out.hits;
      ++(side == 0 ? out.hits_left : out.hits_right);
      int64_t idx = s.find(shape, hit.cell.i, hit.cell.j, hit.cell.k);
      if (idx >= 0) {
        r.has_normal = 1;
        r.surface_index = uint32_t(idx);
        ++out.hits_with_normal;
        if (rs.want_normals) r.angle_deg = contact_angle_deg(s.normals[idx], f.x);
      }
    }
  }
}

}  // namespace graspmap
