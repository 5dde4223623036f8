#include "graspmap/probes.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace graspmap {

bool ProbeTerms::operator==(const ProbeTerms& o) const {
  return region_total == o.region_total && region_occupied == o.region_occupied &&
         collisions == o.collisions && rays == o.rays && hits == o.hits &&
         hits_left == o.hits_left && hits_right == o.hits_right &&
         hits_with_normal == o.hits_with_normal;
}

ProbeTerms terms_of(const gm_probes& p) {
  return {p.region_total, p.region_occupied, p.collisions, p.rays,
          p.hits,         p.hits_left,       p.hits_right, p.hits_with_normal};
}

gm_metric_context ProbeSetup::context() const {
  return {leaf, width, depth, thickness, pairs(), ny, nz};
}

ProbeSetup make_probe_setup(const Gripper& g, double leaf, uint32_t needs) {
  ProbeSetup s;
  s.leaf = leaf;
  s.eps = 1e-6 * leaf;
  s.width = g.width;
  s.depth = g.depth;
  s.thickness = g.thickness;
  s.region = g.region();
  s.body = g.body;
  if (needs & GM_NEEDS_NORMALS) needs |= GM_NEEDS_RAYS;
  s.needs = needs | GM_NEEDS_REGION;
  s.ny = uint32_t(std::max<long>(1, std::lround(g.depth / leaf)));
  s.nz = uint32_t(std::max<long>(1, std::lround(g.thickness / leaf)));
  // Cell centres of the region's y-z face: y_b = (b + 1/2) D/ny,
  // z_c = -T/2 + (c + 1/2) T/nz; pair p = b*nz + c.
  for (uint32_t b = 0; b < s.ny; ++b)
    for (uint32_t c = 0; c < s.nz; ++c) {
      s.ray_y.push_back((double(b) + 0.5) * g.depth / double(s.ny));
      s.ray_z.push_back(-g.thickness / 2 + (double(c) + 0.5) * g.thickness / double(s.nz));
    }
  return s;
}

double contact_angle_deg(const Vec3& n, const Vec3& u) {
  double c = std::fabs(dot(n, u));
  return std::acos(c < 1.0 ? c : 1.0) * 180.0 / M_PI;
}

IndexRange box_index_range(const Box& b, const Frame& f, double h, double eps) {
  IndexRange r;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int c = 0; c < 8; ++c) {
    Vec3 p = frame_point(f, (c & 1) ? b.hi.x + eps : b.lo.x - eps,
                         (c & 2) ? b.hi.y + eps : b.lo.y - eps,
                         (c & 4) ? b.hi.z + eps : b.lo.z - eps);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  // Exactly the centres (i + 1/2) h inside the bounding box [lo, hi] of the
  // eps-widened posed box (the reference path's definition: every voxel
  // centre of the bounding box is looked up). `slack`, in voxels, covers only
  // the rounding of the corners and of box_contains (about 1e-15 of the
  // coordinates' magnitude), far below a voxel: no whole layer of centres
  // outside the bounding box is added.
  double mag = std::fabs(f.o.x) + std::fabs(f.o.y) + std::fabs(f.o.z);
  for (int a = 0; a < 3; ++a) mag = std::max(mag, std::max(std::fabs(lo[a]), std::fabs(hi[a])));
  const double slack = 1e-12 * mag / h + 1e-9;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = int64_t(std::ceil(lo[a] / h - 0.5 - slack));
    r.hi[a] = int64_t(std::floor(hi[a] / h - 0.5 + slack));
  }
  return r;
}

namespace {

// One slab of a posed box along frame axis `ax`: the set of i in [lo, hi]
// whose centre passes both of box_contains' comparisons for that axis. The
// local coordinate is monotone in i (each rounding step is monotone), so the
// set is an interval; its ends are estimated in real arithmetic and then
// confirmed with the exact comparisons, stepping where the estimate is off.
struct Slab {
  Vec3 a;
  double lo, hi;  // already widened by eps
};

inline double slab_coord(const Slab& s, const Vec3& o, int64_t i, double qy, double qz, double h) {
  return local_coord(s.a, o, voxel_centre(int32_t(i), h), qy, qz);
}

void slab_interval(const Slab& s, const Vec3& o, double h, double qy, double qz, int64_t lo,
                   int64_t hi, int64_t& i0, int64_t& i1) {
  auto pass_lo = [&](int64_t i) { return !(slab_coord(s, o, i, qy, qz, h) < s.lo); };
  auto pass_hi = [&](int64_t i) { return !(slab_coord(s, o, i, qy, qz, h) > s.hi); };
  if (s.a.x == 0.0) {
    // The coordinate does not depend on i: all or nothing.
    if (pass_lo(lo) && pass_hi(lo)) {
      i0 = lo;
      i1 = hi;
    } else {
      i0 = hi + 1;
      i1 = hi;
    }
    return;
  }
  const double C = s.a.y * (qy - o.y) + s.a.z * (qz - o.z);
  auto solve = [&](double bound) {
    double x = ((bound - C) / s.a.x + o.x) / h - 0.5;
    if (!(x > double(lo) - 2)) return lo - 1;
    if (!(x < double(hi) + 2)) return hi + 1;
    return int64_t(std::floor(x));
  };
  // Rising coordinate: pass_lo holds from some i on, pass_hi up to some i.
  // Falling coordinate: the other way round.
  auto first_true = [&](auto pred, int64_t i) {  // pred false...true
    i = std::clamp<int64_t>(i, lo, hi + 1);
    while (i > lo && pred(i - 1)) --i;
    while (i <= hi && !pred(i)) ++i;
    return i;
  };
  auto last_true = [&](auto pred, int64_t i) {  // pred true...false
    i = std::clamp<int64_t>(i, lo - 1, hi);
    while (i < hi && pred(i + 1)) ++i;
    while (i >= lo && !pred(i)) --i;
    return i;
  };
  if (s.a.x > 0) {
    i0 = first_true(pass_lo, solve(s.lo));
    i1 = last_true(pass_hi, solve(s.hi));
  } else {
    i0 = first_true(pass_hi, solve(s.hi));
    i1 = last_true(pass_lo, solve(s.lo));
  }
}

}  // namespace

void row_interval(const Box& b, const Frame& f, double h, double eps, int32_t j, int32_t k,
                  int64_t lo, int64_t hi, int64_t& i0, int64_t& i1) {
  const double qy = voxel_centre(j, h), qz = voxel_centre(k, h);
  const Slab slabs[3] = {{f.x, b.lo.x - eps, b.hi.x + eps},
                         {f.y, b.lo.y - eps, b.hi.y + eps},
                         {f.z, b.lo.z - eps, b.hi.z + eps}};
  i0 = lo;
  i1 = hi;
  for (const Slab& s : slabs) {
    int64_t a, c;
    slab_interval(s, f.o, h, qy, qz, i0, i1, a, c);
    i0 = a;
    i1 = c;
    if (i0 > i1) return;
  }
}

// ---- the coarse brick index -----------------------------------------------

uint64_t BrickIndex::bytes_for(const GridShape& s, int x_shift) {
  const int64_t B = int64_t(1) << kShift, X = int64_t(1) << x_shift;
  return uint64_t((s.nx + X - 1) / X + 1) * uint64_t((s.ny + B - 1) / B + 1) * uint64_t((s.nz + B - 1) / B + 1) *
         sizeof(uint32_t);
}

template <class G>
BrickIndex::BrickIndex(const G& g) {
  const GridShape& sh = g.shape();
  min_ = sh.min;
  nx_ = sh.nx;
  ny_ = sh.ny;
  nz_ = sh.nz;
  // Over a sparse grid, one cell per sparse brick (64 long in x): the index
  // then costs what its top table does.
  xs_ = std::is_same_v<G, SparseGrid> ? kSparseShiftX : kShift;
  const int64_t B = int64_t(1) << kShift, X = int64_t(1) << xs_;
  bx_ = (nx_ + X - 1) / X;
  by_ = (ny_ + B - 1) / B;
  bz_ = (nz_ + B - 1) / B;
  if (nx_ <= 0 || ny_ <= 0 || nz_ <= 0) return;
  // Flags first (one byte per brick), then the prefix sums in place.
  sat_.assign(size_t((bx_ + 1) * (by_ + 1) * (bz_ + 1)), 0u);
  auto cell = [&](int64_t x, int64_t y, int64_t z) -> uint32_t& {
    return sat_[size_t((z * (by_ + 1) + y) * (bx_ + 1) + x)];
  };
  const int per_word = int(64 / X);  // cells per word: 8, or 1 over a sparse grid
  const uint64_t cell_mask = X >= 64 ? ~uint64_t(0) : (uint64_t(1) << X) - 1;
  g.for_each_word([&](int64_t w, int64_t dj, int64_t dk, uint64_t v) {
    if (!v) return;
    for (int b = 0; b < per_word; ++b)
      if ((v >> (b * X)) & cell_mask) cell(w * per_word + b + 1, (dj >> kShift) + 1, (dk >> kShift) + 1) = 1;
  });
  for (int64_t z = 1; z <= bz_; ++z)
    for (int64_t y = 1; y <= by_; ++y)
      for (int64_t x = 1; x <= bx_; ++x)
        cell(x, y, z) += cell(x - 1, y, z) + cell(x, y - 1, z) + cell(x, y, z - 1) -
                         cell(x - 1, y - 1, z) - cell(x - 1, y, z - 1) - cell(x, y - 1, z - 1) +
                         cell(x - 1, y - 1, z - 1);
}

template BrickIndex::BrickIndex(const OccupancyGrid&);
template BrickIndex::BrickIndex(const SparseGrid&);

bool BrickIndex::any(int64_t i0, int64_t i1, int64_t j0, int64_t j1, int64_t k0, int64_t k1) const {
  if (sat_.empty()) return false;
  i0 = std::max<int64_t>(i0 - min_.i, 0);
  i1 = std::min<int64_t>(i1 - min_.i, nx_ - 1);
  j0 = std::max<int64_t>(j0 - min_.j, 0);
  j1 = std::min<int64_t>(j1 - min_.j, ny_ - 1);
  k0 = std::max<int64_t>(k0 - min_.k, 0);
  k1 = std::min<int64_t>(k1 - min_.k, nz_ - 1);
  if (i0 > i1 || j0 > j1 || k0 > k1) return false;
  const int64_t x0 = i0 >> xs_, x1 = (i1 >> xs_) + 1, y0 = j0 >> kShift,
                y1 = (j1 >> kShift) + 1, z0 = k0 >> kShift, z1 = (k1 >> kShift) + 1;
  const int64_t n = int64_t(at(x1, y1, z1)) - at(x0, y1, z1) - at(x1, y0, z1) - at(x1, y1, z0) +
                    at(x0, y0, z1) + at(x0, y1, z0) + at(x1, y0, z0) - at(x0, y0, z0);
  return n != 0;
}

// ---- the fast path -----------------------------------------------------------
//
// Per candidate, the three local coordinates of a centre (i, j, k) are
//   c_s = (a_s.x * (qx - o.x) + a_s.y * (qy - o.y)) + a_s.z * (qz - o.z)
// for the frame axes a_0 = x, a_1 = y, a_2 = z: exactly local_coord's
// expression, so every comparison below is box_contains' own. The terms in
// qy and qz are the same for every box of the gripper, so they are computed
// once per row; a membership test at i is then one subtraction and three
// multiply-adds (without contraction). Each box keeps its faces widened by
// eps exactly as box_contains computes them (lo - eps, hi + eps).
//
// A row's interval is found from an estimate (the real-arithmetic solution,
// with precomputed reciprocals) and then settled by exact tests only: a
// failed test says, per failing slab, on which side of i the slab's passing
// set lies (each slab's coordinate is monotone in i), so the walk knows
// which way to go, and a row is proven empty as soon as two slabs point in
// opposite directions. No estimate error can change the result; it only
// costs steps.

namespace {

#if defined(__GNUC__) && !defined(__clang__)
#define GM_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define GM_ALWAYS_INLINE inline
#endif
// The box counts are compiled twice, for the baseline x86-64 and with the
// POPCNT instruction, picked at load time (GCC function multiversioning):
// without it every popcount is a libgcc call. Same integer results.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define GM_HOT_CLONES __attribute__((target_clones("popcnt", "default")))
#else
#define GM_HOT_CLONES
#endif

// voxel_centre's expression, forced inline so that it compiles into the
// multiversioned caller (GCC does not inline default-target functions there).
GM_ALWAYS_INLINE double centre_of(int64_t v, double h) { return (double(int32_t(v)) + 0.5) * h; }

struct FrameRows {
  double h = 0, ox = 0, oy = 0, oz = 0;
  double ax[3], ay[3], az[3];
  double inv[3];  // 1 / (a_s.x * h), 0 when a_s.x == 0 (no estimate from that slab)
  double tol[3];  // bound on |estimated root - true root| + rounding of the test, in voxels
  double tol_max = 0;  // the largest over the slabs that move along a row
  double off = 0; // o.x / h - 0.5
  // Per row (j, k):
  double Y[3], Z[3], C[3];
  mutable uint64_t tests = 0;  // exact membership tests made (statistics)
  // `mag` bounds the magnitude of every coordinate the tests combine.
  void set_frame(const Frame& f, double leaf, double mag) {
    h = leaf;
    ox = f.o.x;
    oy = f.o.y;
    oz = f.o.z;
    const Vec3* a[3] = {&f.x, &f.y, &f.z};
    for (int s = 0; s < 3; ++s) {
      ax[s] = a[s]->x;
      ay[s] = a[s]->y;
      az[s] = a[s]->z;
      inv[s] = ax[s] != 0.0 ? 1.0 / (ax[s] * h) : 0.0;
      tol[s] = ax[s] != 0.0 ? 1e-14 * mag / (std::fabs(ax[s]) * h) + 1e-9 : 0.0;
      tol_max = std::max(tol_max, tol[s]);
    }
    off = ox / h - 0.5;
  }
  void set_k(int64_t k) {
    const double qz = centre_of(k, h);
    for (int s = 0; s < 3; ++s) Z[s] = az[s] * (qz - oz);
  }
  void set_j(int64_t j) {
    const double qy = centre_of(j, h);
    for (int s = 0; s < 3; ++s) {
      Y[s] = ay[s] * (qy - oy);
      C[s] = Y[s] + Z[s];
    }
  }
};

struct PosedBox {
  double L[3], H[3];  // faces widened by eps, as box_contains computes them
  IndexRange r;
  bool active = true;
  int64_t cur_kb = INT64_MIN;  // brick layer of the cached skip test
  bool column_any = true;
  void set(const Box& b, double eps) {
    L[0] = b.lo.x - eps;
    L[1] = b.lo.y - eps;
    L[2] = b.lo.z - eps;
    H[0] = b.hi.x + eps;
    H[1] = b.hi.y + eps;
    H[2] = b.hi.z + eps;
  }
  bool has_row(int64_t j, int64_t k) const {
    return j >= r.lo[1] && j <= r.hi[1] && k >= r.lo[2] && k <= r.hi[2];
  }
};

enum : int { kInside = 0, kUp = 1, kDown = 2, kEmpty = 3 };

// Where centre i of the current row stands against box b.
inline int classify(const FrameRows& c, const PosedBox& b, int64_t i) {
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

// Floor of a finite x with |x| < 2^62, without a library call.
inline int64_t floor_i(double x) {
  int64_t t = int64_t(x);
  return double(t) > x ? t - 1 : t;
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
// Otherwise (faces on lattice centres, tiny slopes) the exact walk below
// settles it with box_contains' comparisons.
inline bool box_row(const FrameRows& c, const PosedBox& b, int64_t lo, int64_t hi, int64_t& i0,
                    int64_t& i1) {
  if (lo > hi) return false;
  double rl = -INFINITY, ru = INFINITY;  // largest lower root, smallest upper root
  for (int s = 0; s < 3; ++s) {
    if (c.inv[s] == 0.0) {
      // a_s.x == 0: the coordinate is C_s = Y_s + Z_s at every i, exactly
      // as the test computes it ((0*dx + Y) + Z).
      if (c.C[s] < b.L[s] || c.C[s] > b.H[s]) return false;
      continue;
    }
    const double tl = (b.L[s] - c.C[s]) * c.inv[s] + c.off;
    const double th = (b.H[s] - c.C[s]) * c.inv[s] + c.off;
    const double a = c.ax[s] > 0 ? tl : th, z = c.ax[s] > 0 ? th : tl;
    rl = a > rl ? a : rl;
    ru = z < ru ? z : ru;
  }
  const double flo = double(lo), fhi = double(hi);
  if (c.tol_max <= 0.25) {
    bool safe = true;
    int64_t a = lo, z = hi;
    if (rl > flo - 1) {
      if (rl < fhi + 1) {
        const int64_t f = floor_i(rl);
        const double fr = rl - double(f);
        safe = fr > c.tol_max && fr < 1 - c.tol_max;
        a = std::max(lo, f + 1);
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
          z = std::min(hi, f);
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

// The index range of the centres a posed box can hold, tight: box_index_range
// pads by a whole voxel per side for the reference's plain loop; here the
// padding is `slack` voxels (far above the rounding of the corners, far below
// a voxel). Every centre inside the box lies inside both ranges, so both paths
// count the same centres.
GM_ALWAYS_INLINE IndexRange tight_index_range(const Box& b, const Frame& f, double h, double eps,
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
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = ctr[a] - ext[a];
    hi[a] = ctr[a] + ext[a];
  }
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = -floor_i(-(lo[a] / h - 0.5 - slack));  // ceil
    r.hi[a] = floor_i(hi[a] / h - 0.5 + slack);
  }
  return r;
}

// Occupied voxels among i0..i1 (world indices) of a row of either layout (grid.hpp).
template <class Row>
GM_ALWAYS_INLINE uint64_t span_count(const Row& r, int64_t mini, int64_t nx, int64_t i0, int64_t i1) {
  return count_row_span(r, mini, nx, i0, i1);
}

template <class G>
GM_HOT_CLONES void probe_boxes(const G& g, const ProbeSetup& setup, const Frame& f,
                               gm_probes& out, const BrickIndex* bricks, ProbeStats* st);

}  // namespace

template <class G>
void probe_fast(const G& g, const Surface& s, const ProbeSetup& setup,
                const Frame& f, gm_probes& out, gm_ray* rays, const BrickIndex* bricks,
                ProbeStats* stats) {
  out = gm_probes{};
  probe_boxes(g, setup, f, out, bricks, stats);
  if (setup.rays()) {
    GridAccessor acc(g);
    if (stats) {
      ++stats->candidates;
      probe_rays(s, g, setup, f,
                 [&](int32_t i, int32_t j, int32_t k) {
                   ++stats->ray_cells;
                   return acc.occupied(i, j, k);
                 },
                 out, rays);
      stats->surface_lookups += out.hits;
    } else {
      probe_rays(s, g, setup, f, [&](int32_t i, int32_t j, int32_t k) { return acc.occupied(i, j, k); },
                 out, rays);
    }
  } else if (stats) {
    ++stats->candidates;
  }
}

namespace {

// Words a span count reads (for the statistics).
inline uint64_t span_words(int64_t mini, int64_t nx, int64_t i0, int64_t i1) {
  int64_t a = std::max<int64_t>(i0 - mini, 0), b = std::min<int64_t>(i1 - mini, nx - 1);
  return a > b ? 0 : uint64_t((b >> 6) - (a >> 6) + 1);
}

template <class G>
void probe_boxes(const G& g, const ProbeSetup& setup, const Frame& f, gm_probes& out,
                 const BrickIndex* bricks, ProbeStats* st) {
  using Row = typename G::Row;
  const int64_t gmi = g.shape().min.i, gnx = g.shape().nx;
  const double h = setup.leaf, eps = setup.eps;
  uint64_t words = 0, rows = 0, box_rows = 0, queries = 0;
  auto cnt = [&](const Row& r, int64_t a, int64_t c) {
    if (st) words += span_words(gmi, gnx, a, c);
    return span_count(r, gmi, gnx, a, c);
  };
  const bool body = (setup.needs & GM_NEEDS_BODY) != 0 && !setup.body.empty();
  const size_t nb = body ? std::min(setup.body.size(), kMaxBodyBoxes) : 0;

  // A bound on every coordinate magnitude the tests combine: |o| plus twice
  // the farthest box corner plus a few voxels of index-range padding.
  double corner = 0;
  auto reach_of = [&](const Box& b) {
    const double r = std::max(std::fabs(b.lo.x), std::fabs(b.hi.x)) +
                     std::max(std::fabs(b.lo.y), std::fabs(b.hi.y)) +
                     std::max(std::fabs(b.lo.z), std::fabs(b.hi.z));
    corner = std::max(corner, r);
  };
  reach_of(setup.region);
  for (size_t b = 0; b < nb; ++b) reach_of(setup.body[b]);
  const double mag = std::fabs(f.o.x) + std::fabs(f.o.y) + std::fabs(f.o.z) + 2 * corner + 8 * h;
  FrameRows fr;
  fr.set_frame(f, h, mag);
  PosedBox reg;
  reg.set(setup.region, eps);
  const double slack = 1e-12 * mag / h + 1e-6;
  reg.r = tight_index_range(setup.region, f, h, eps, slack);
  PosedBox bx[kMaxBodyBoxes];
  // Rows to visit: the region's and those of the body boxes that can meet
  // an occupied voxel at all.
  IndexRange all = reg.r;
  size_t nactive = 0;
  for (size_t b = 0; b < nb; ++b) {
    PosedBox& p = bx[b];
    p.set(setup.body[b], eps);
    p.r = tight_index_range(setup.body[b], f, h, eps, slack);
    p.active = !bricks || bricks->any(p.r.lo[0], p.r.hi[0], p.r.lo[1], p.r.hi[1], p.r.lo[2], p.r.hi[2]);
    if (!p.active) continue;
    ++nactive;
    for (int a = 0; a < 3; ++a) {
      all.lo[a] = std::min(all.lo[a], p.r.lo[a]);
      all.hi[a] = std::max(all.hi[a], p.r.hi[a]);
    }
  }
  const Index3 gmin = g.shape().min;
  const int64_t gny = g.shape().ny, gnz = g.shape().nz;
  constexpr int kB = BrickIndex::kShift;
  Span iv[kMaxBodyBoxes];
  uint32_t total = 0, occ = 0, coll = 0;
  for (int64_t k = all.lo[2]; k <= all.hi[2]; ++k) {
    // The j-range this layer needs: the union over the boxes that hold k.
    int64_t j0 = INT64_MAX, j1 = INT64_MIN;
    if (k >= reg.r.lo[2] && k <= reg.r.hi[2]) {
      j0 = reg.r.lo[1];
      j1 = reg.r.hi[1];
    }
    // The body boxes that hold layer k, in box order.
    uint8_t act[kMaxBodyBoxes];
    size_t na = 0;
    for (size_t b = 0; b < nb; ++b) {
      const PosedBox& p = bx[b];
      if (!p.active || k < p.r.lo[2] || k > p.r.hi[2]) continue;
      act[na++] = uint8_t(b);
      j0 = std::min(j0, p.r.lo[1]);
      j1 = std::max(j1, p.r.hi[1]);
    }
    if (j0 > j1) continue;
    fr.set_k(k);
    const int64_t kb = (k - gmin.k) >> kB;
    const int64_t dk = k - gmin.k;
    const bool dk_ok = dk >= 0 && dk < gnz;
    const typename G::Layer layer = dk_ok ? g.layer_local(dk) : typename G::Layer{};
    const bool reg_k = k >= reg.r.lo[2] && k <= reg.r.hi[2];
    for (int64_t j = j0; j <= j1; ++j) {
      ++rows;
      const int64_t dj = j - gmin.j;
      const Row row = (dj >= 0 && dj < gny && dk_ok) ? g.row_in_layer(layer, dj) : Row{};
      const bool in_reg = reg_k && j >= reg.r.lo[1] && j <= reg.r.hi[1];
      // Body intervals first: a row none of them needs costs no set-up.
      size_t n = 0;
      bool row_set = false;
      if (na && row) {
        for (size_t q = 0; q < na; ++q) {
          PosedBox& p = bx[act[q]];
          if (j < p.r.lo[1] || j > p.r.hi[1]) continue;
          // A brick layer (8 values of k) of the box that meets no occupied
          // brick needs no row of it looked at.
          if (bricks && kb != p.cur_kb) {
            p.cur_kb = kb;
            const int64_t bk0 = gmin.k + (kb << kB);
            ++queries;
            p.column_any = bricks->any(p.r.lo[0], p.r.hi[0], p.r.lo[1], p.r.hi[1],
                                       std::max(p.r.lo[2], bk0),
                                       std::min(p.r.hi[2], bk0 + (1 << kB) - 1));
          }
          if (!p.column_any) continue;
          if (cnt(row, p.r.lo[0], p.r.hi[0]) == 0) continue;
          if (!row_set) {
            fr.set_j(j);
            row_set = true;
          }
          int64_t a, c;
          ++box_rows;
          if (box_row(fr, p, p.r.lo[0], p.r.hi[0], a, c)) iv[n++] = {a, c};
        }
      }
      int64_t r0 = 1, r1 = 0;
      if (in_reg) {
        if (!row_set) {
          fr.set_j(j);
          row_set = true;
        }
        ++box_rows;
        if (box_row(fr, reg, reg.r.lo[0], reg.r.hi[0], r0, r1)) {
          total += uint32_t(r1 - r0 + 1);
          occ += uint32_t(cnt(row, r0, r1));
        } else {
          r0 = 1;
          r1 = 0;
        }
      }
      if (n == 0) continue;
      // Union of the body intervals (each voxel once), minus the region's.
      for (size_t q = 1; q < n; ++q)  // insertion sort by start: n is small
        for (size_t t = q; t > 0 && iv[t].a < iv[t - 1].a; --t) std::swap(iv[t], iv[t - 1]);
      auto count = [&](int64_t a, int64_t c) {
        if (r0 <= r1) {  // subtract [r0, r1]
          uint64_t m = 0;
          if (a < r0) m += cnt(row, a, std::min(c, r0 - 1));
          if (c > r1) m += cnt(row, std::max(a, r1 + 1), c);
          return m;
        }
        return cnt(row, a, c);
      };
      int64_t ca = iv[0].a, cc = iv[0].c;
      for (size_t q = 1; q < n; ++q) {
        if (iv[q].a <= cc + 1) {
          cc = std::max(cc, iv[q].c);
        } else {
          coll += uint32_t(count(ca, cc));
          ca = iv[q].a;
          cc = iv[q].c;
        }
      }
      coll += uint32_t(count(ca, cc));
    }
  }
  out.region_total = total;
  out.region_occupied = occ;
  out.collisions = coll;
  if (st) {
    st->rows += rows;
    st->box_rows += box_rows;
    st->tests += fr.tests;
    st->span_words += words;
    st->brick_queries += queries + (bricks ? nb : 0);
  }
}

}  // namespace

template void probe_fast<OccupancyGrid>(const OccupancyGrid&, const Surface&, const ProbeSetup&, const Frame&,
                                        gm_probes&, gm_ray*, const BrickIndex*, ProbeStats*);
template void probe_fast<SparseGrid>(const SparseGrid&, const Surface&, const ProbeSetup&, const Frame&,
                                     gm_probes&, gm_ray*, const BrickIndex*, ProbeStats*);

}  // namespace graspmap
