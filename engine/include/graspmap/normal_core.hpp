// The normal of one surface voxel (normals.cpp explains the estimator), as
// plain code over plain data (hd.hpp): the CPU's estimate_normals and the
// cuda backend's normal kernel run this one function. Every sum is over
// integer offsets in int64 (exact, order-free); the covariance and Eigen's
// 3x3 solver (device-capable in Eigen 3.4) use +, -, *, / and sqrt only, so
// host and device compute the same bits.
#pragma once

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>

#include "graspmap/core/geometry.hpp"
#include "graspmap/grid.hpp"
#include "graspmap/core/hd.hpp"

namespace graspmap {

namespace normal_detail {

constexpr int kMinRadius = 2;   // below, the ball is too small for a plane fit
constexpr int kMaxRadius = 31;  // a cube row spans 2r+1 <= 63 bits: one word
// Half-thickness (voxels) of the slab kept about the plane, per refinement.
constexpr double kSlab0 = 1.5, kSlab1 = 1.0;
constexpr int kRefinements = 2;
constexpr double kLineVariance = 0.5;
constexpr double kSignEpsilon = 0.05;  // material offset from the surface layer: none below
constexpr double kSheetOffset = 0.75;  // voxel offset from a one-voxel sheet's plane: <= ~0.6

// Where bits [a, a+len) of a grid row lie (local voxel indices, may stick
// out of [0, nx)), len <= 63: the same for every row of one voxel's cube,
// so found once per voxel and then read off each row with two loads.
struct RowWindow {
  int64_t w = 0;      // the word of the first bit inside the grid
  int64_t w1 = 0;     // the word after it, or w where the row ends there (its bits then lie outside the mask)
  int off = 0;        // that bit's offset in word w
  int shift = 0;      // where that bit goes in the result
  uint64_t mask = 0;  // the window's bits inside the grid; 0 when none is
};

GM_HD_INLINE RowWindow row_window(int64_t a, int64_t len, int64_t nx, int64_t wpr) {
  RowWindow win;
  const int64_t lo = hd_max<int64_t>(a, 0), hi = hd_min<int64_t>(a + len - 1, nx - 1);
  if (lo > hi) return win;
  win.w = lo >> 6;
  win.w1 = win.w + 1 < wpr ? win.w + 1 : win.w;
  win.off = int(lo & 63);
  win.shift = int(lo - a);
  win.mask = (uint64_t(1) << (hi - lo + 1)) - 1u;
  return win;
}

// The window's bits of row r (inside the grid) of either layout: bit 0 of
// the result is voxel a. Without a branch: word w1 shifted in by 64 - off
// in two steps is nothing when off is 0.
// Inside: the whole window lies inside the grid (no shift, every bit kept),
// the case of most voxels, for which the compiler drops both.
template <bool Inside, class Row>
GM_HD_INLINE uint64_t window_bits(const Row& r, const RowWindow& win) {
  const uint64_t v = (row_word(r, win.w) >> win.off) | ((row_word(r, win.w1) << 1) << (63 - win.off));
  return Inside ? v : (v & win.mask) << win.shift;
}

// The bits b of a word whose index has bit k set (k < 6).
GM_HD_INLINE uint64_t index_bit_mask(int k) {
  switch (k) {
    case 0: return 0xAAAAAAAAAAAAAAAAull;
    case 1: return 0xCCCCCCCCCCCCCCCCull;
    case 2: return 0xF0F0F0F0F0F0F0F0ull;
    case 3: return 0xFF00FF00FF00FF00ull;
    case 4: return 0xFFFF0000FFFF0000ull;
    default: return 0xFFFFFFFF00000000ull;
  }
}

// The sum of the indices of the set bits of m, all below 2^slices (<= 6):
// sum over k of 2^k popcount(m & index_bit_mask(k)), the same integer as
// adding the indices one bit at a time.
GM_HD_INLINE int64_t bit_index_sum(uint64_t m, const uint64_t* slice, int slices) {
  int64_t s = 0;
  for (int k = 0; k < slices; ++k) s += int64_t(popcount64(m & slice[k])) << k;
  return s;
}

// A surface voxel of the ball: its offset from the voxel whose normal is
// estimated (|x|, |y|, |z| <= kMaxRadius).
struct Off {
  int8_t x, y, z;
};

// The integer moments of a set of offsets, gathered a cube row (y, z) at a
// time from the row's count and sums of x and x^2. Exact, so the same set
// gives the same moments in any order.
struct Moments {
  int64_t n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
  GM_HD_INLINE void add_row(int64_t y, int64_t z, int64_t rn, int64_t rx, int64_t rxx) {
    n += rn;
    sx += rx;
    sy += y * rn;
    sz += z * rn;
    sxx += rxx;
    syy += y * y * rn;
    szz += z * z * rn;
    sxy += y * rx;
    sxz += z * rx;
    syz += y * z * rn;
  }
  GM_HD_INLINE bool operator==(const Moments& o) const {
    return n == o.n && sx == o.sx && sy == o.sy && sz == o.sz && sxx == o.sxx && syy == o.syy && szz == o.szz &&
           sxy == o.sxy && sxz == o.sxz && syz == o.syz;
  }
};

struct Fit {
  bool ok = false;  // false: fewer than 3 voxels, or collinear ones
  Vec3 c, n;        // centroid and unit normal (smallest-eigenvalue eigenvector)
};

// Least-squares plane of offsets with moments m: a function of the moments
// alone, so equal moments give the same bits.
GM_HD inline Fit fit_moments(const Moments& m) {
  Fit f;
  if (m.n < 3) return f;
  const double dn = double(m.n);
  f.c = {double(m.sx) / dn, double(m.sy) / dn, double(m.sz) / dn};
  // n times the covariance: S2 - s s^T / n.
  Eigen::Matrix3d c;
  c(0, 0) = double(m.sxx) - double(m.sx) * f.c.x;
  c(1, 1) = double(m.syy) - double(m.sy) * f.c.y;
  c(2, 2) = double(m.szz) - double(m.sz) * f.c.z;
  c(0, 1) = c(1, 0) = double(m.sxy) - double(m.sx) * f.c.y;
  c(0, 2) = c(2, 0) = double(m.sxz) - double(m.sx) * f.c.z;
  c(1, 2) = c(2, 1) = double(m.syz) - double(m.sy) * f.c.z;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c);
  // Collinear voxels (a one-voxel line, straight or digital): a 26-connected
  // digital line strays at most half a voxel from its axis in each of the two
  // minor axes, so its variance across is <= 0.5; any patch of a surface
  // spreads much further in its second direction.
  if (!(es.eigenvalues()(1) > kLineVariance * dn)) return f;
  Eigen::Vector3d e = es.eigenvectors().col(0);
  e /= e.norm();
  f.n = {e(0), e(1), e(2)};
  f.ok = true;
  return f;
}

// The moments of the offsets pts[0, count) (in cube-row order) within
// `slab` of the plane of `cur`. The distance is the one expression
// ((x - c.x) n.x + (y - c.y) n.y) + (z - c.z) n.z, its three products
// taken from a table over x and once per row.
GM_HD inline Moments slab_moments(const Off* pts, uint32_t count, const Fit& cur, double slab, int r) {
  double xt[2 * kMaxRadius + 1];
  for (int x = -r; x <= r; ++x) xt[x + r] = (double(x) - cur.c.x) * cur.n.x;
  Moments m;
  for (uint32_t q = 0; q < count;) {
    const int y = pts[q].y, z = pts[q].z;
    const double ty = (double(y) - cur.c.y) * cur.n.y, tz = (double(z) - cur.c.z) * cur.n.z;
    int64_t rn = 0, rx = 0, rxx = 0;
    for (; q < count && pts[q].y == y && pts[q].z == z; ++q) {
      // Without a branch: on a curved patch the test goes either way.
      const int64_t x = pts[q].x, keep = -int64_t(std::fabs((xt[x + r] + ty) + tz) <= slab);
      rn -= keep;
      rx += x & keep;
      rxx += (x * x) & keep;
    }
    m.add_row(y, z, rn, rx, rxx);
  }
  return m;
}

}  // namespace normal_detail

// The estimator's tables for one radius, as plain data: the cube [-r, r]^3
// is side^2 rows of side = 2r+1 bits, bit x+r of row (y+r)+(z+r)*side being
// offset (x, y, z); ball_mask[row] marks |d|^2 <= r^2. The arrays held by
// value travel with the tables to a device.
struct NormalTables {
  int r = 5, side = 11;
  const uint64_t* ball_mask = nullptr;  // side^2
  uint32_t ball = 0;                    // offsets in the ball: the capacity `pts` needs
  int slices = 4;                       // bits of a cube row's highest index, 2r
  // The ball's rows of layer z are y in [-ball_y[z + r], ball_y[z + r]].
  int8_t ball_y[2 * normal_detail::kMaxRadius + 1] = {};
  // The voxels containing t' d (t' = 1/4, 1/2, 3/4), whose being interior
  // hides offset d from the centre, coordinate by coordinate: c t' rounded
  // (halves away from zero), plus r, is hide_at[t][c + r].
  uint8_t hide_at[3][2 * normal_detail::kMaxRadius + 1] = {};
};

// The fixed unit vector of voxels without a defined normal (normals.hpp).
GM_HD_INLINE Vec3 undefined_normal_hd() { return {0.0, 0.0, 1.0}; }

namespace normal_detail {

// Rows lo..hi (y offsets) of one layer of the cube: ball (and occ, srf)
// point at the layer's row y = 0.
template <bool Inside, class G>
GM_HD_INLINE void gather_rows(const G& g, const G& surf, const typename G::Layer& lg, const typename G::Layer& ls,
                              const RowWindow& win, const uint64_t* ball, int64_t dj, int lo, int hi, uint64_t* occ,
                              uint64_t* srf) {
  for (int y = lo; y <= hi; ++y) {
    occ[y] = window_bits<Inside>(g.row_in_layer(lg, dj + y), win) & ball[y];
    srf[y] = window_bits<Inside>(surf.row_in_layer(ls, dj + y), win) & ball[y];
  }
}

}  // namespace normal_detail

// The ball's bits of surface voxel v's cube, `surf` being the grid of the
// same layout holding the surface voxels only: occ (occupied) and srf
// (surface), side^2 words each, of which only the rows the ball reaches are
// written, and only their ball bits kept.
template <class G>
GM_HD_INLINE void gather_ball(const G& grid, const G& surface, const NormalTables& t, Index3 v, uint64_t* occ,
                              uint64_t* srf) {
  using namespace normal_detail;
  // Local copies: the stores into occ and srf could otherwise alias the
  // views' words, and every row would reload them.
  const G g = grid, surf = surface;
  const GridShape sh = g.shape();
  const int r = t.r, side = t.side;
  // The cube's x = -r is local voxel v.i - min.i - r of every row.
  const RowWindow win = row_window(int64_t(v.i) - sh.min.i - r, side, sh.nx, sh.words_per_row());
  const int64_t dj = int64_t(v.j) - sh.min.j, dk = int64_t(v.k) - sh.min.k;
  const bool inside = win.shift == 0 && win.mask == (uint64_t(1) << side) - 1u;
  for (int z = -r; z <= r; ++z) {
    // A layer at a time: its rows are found from the layer's, without the
    // per-row bounds and offsets of row(j, k). Rows outside the grid read 0.
    const int ry = t.ball_y[z + r], row0 = (z + r) * side + r;  // row0: y = 0
    int lo = -ry, hi = ry;
    if (dk + z < 0 || dk + z >= sh.nz) {
      hi = lo - 1;
    } else {
      lo = int(hd_max<int64_t>(lo, -dj));
      hi = int(hd_min<int64_t>(hi, sh.ny - 1 - dj));
    }
    if (lo != -ry || hi != ry)
      for (int y = -ry; y <= ry; ++y) occ[row0 + y] = srf[row0 + y] = 0;
    if (lo > hi) continue;
    const typename G::Layer lg = g.layer_local(dk + z), ls = surf.layer_local(dk + z);
    if (inside)
      gather_rows<true>(g, surf, lg, ls, win, t.ball_mask + row0, dj, lo, hi, occ + row0, srf + row0);
    else
      gather_rows<false>(g, surf, lg, ls, win, t.ball_mask + row0, dj, lo, hi, occ + row0, srf + row0);
  }
}

// The inward normal from a gathered ball (gather_ball): a function of the
// ball's occ and srf bits alone. Scratch: inner (side^2 words) and pts
// (t.ball entries).
GM_HD_INLINE Vec3 ball_normal(const NormalTables& t, const uint64_t* occ, const uint64_t* srf, uint64_t* inner,
                              normal_detail::Off* pts) {
  using namespace normal_detail;
  const int r = t.r, side = t.side;
  // Occupied, not surface: what hides a voxel. The hiding samples t d of an
  // offset d of the ball lie in rows no farther out than d's own, inside
  // the ball.
  for (int z = -r; z <= r; ++z)
    for (int y = -t.ball_y[z + r], row = y + r + (z + r) * side; y <= t.ball_y[z + r]; ++y, ++row)
      inner[row] = occ[row] & ~srf[row];
  uint64_t slice[6];
  for (int k = 0; k < t.slices; ++k) slice[k] = index_bit_mask(k);
  const uint8_t *at0 = t.hide_at[0], *at1 = t.hide_at[1], *at2 = t.hide_at[2];
  int64_t on = 0, ox = 0, oy = 0, oz = 0;  // occupied voxels in the ball: centre of volume
  Moments visible;                         // of the visible surface voxels: the first plane
  uint32_t np = 0;
  for (int z = -r; z <= r; ++z)
    for (int y = -t.ball_y[z + r]; y <= t.ball_y[z + r]; ++y) {
      const int row = (y + r) + (z + r) * side;
      const uint64_t o = occ[row];
      const int64_t c = popcount64(o);
      on += c;
      ox += bit_index_sum(o, slice, t.slices) - r * c;
      oy += y * c;
      oz += z * c;
      // Surface voxels hidden behind an interior voxel (the far face of
      // a plate) are left out; the near face, and both faces of a wall
      // too thin to have an interior, remain. The three sample rows are
      // the row's own; only their bits move with x.
      const uint64_t h0 = inner[at0[y + r] + at0[z + r] * side], h1 = inner[at1[y + r] + at1[z + r] * side],
                     h2 = inner[at2[y + r] + at2[z + r] * side];
      int64_t rn = 0, rx = 0, rxx = 0;
      uint64_t m = srf[row];
      while (m) {
        const int bit = lowest_bit(m);
        m &= m - 1;
        const uint64_t hidden = ((h0 >> at0[bit]) | (h1 >> at1[bit]) | (h2 >> at2[bit])) & 1u;
        const int64_t x = bit - r, keep = int64_t(hidden) - 1;  // all ones when visible
        pts[np++] = {int8_t(x), int8_t(y), int8_t(z)};
        rn -= keep;
        rx += x & keep;
        rxx += (x * x) & keep;
      }
      visible.add_row(y, z, rn, rx, rxx);
    }
  Fit f = fit_moments(visible);
  if (!f.ok) return undefined_normal_hd();  // isolated voxel, line: undefined
  // Refine on all the ball's surface voxels within a slab about the
  // current plane: the far face of a plate stays outside it. The same
  // voxels as the last fit give the same plane, without a second solve.
  Moments last = visible;
  for (int it = 0; it < kRefinements; ++it) {
    const Moments kept = slab_moments(pts, np, f, it == 0 ? kSlab0 : kSlab1, r);
    if (kept == last) continue;
    const Fit refined = fit_moments(kept);
    if (!refined.ok) break;  // the slab cut a strip out of a curved patch
    f = refined;
    last = kept;
  }
  Vec3 nv = f.n;

  // Inward: from the surface layer (the fitted centroid) towards the centre
  // of volume of the occupied voxels. Measured from the centroid, not from
  // v, so that on a one-voxel sheet, where every occupied voxel is a
  // surface voxel, the offset vanishes whatever the digitisation, and the
  // fixed convention (first component with |c| > 1e-9 positive) gives the
  // whole sheet one orientation. On a wall too thin for an interior the
  // fit spans both faces and that offset vanishes too; there v's own
  // offset from the centre of volume tells its face, once it is larger
  // than a sheet voxel's offset from the sheet's plane can be.
  const double don = double(on);
  const Vec3 cov{double(ox) / don, double(oy) / don, double(oz) / don};
  const double from_layer = dot(nv, cov - f.c), from_voxel = dot(nv, cov);
  bool flip = false;
  if (std::fabs(from_layer) >= kSignEpsilon) {
    flip = from_layer < 0;
  } else if (std::fabs(from_voxel) >= kSheetOffset) {
    flip = from_voxel < 0;
  } else {
    for (int a = 0; a < 3; ++a)
      if (std::fabs(nv[a]) > 1e-9) {
        flip = nv[a] < 0;
        break;
      }
  }
  if (flip) nv = {-nv.x, -nv.y, -nv.z};
  return nv;
}

// The inward normal of surface voxel v of grid g (surf: gather_ball).
// Scratch: occ, srf, inner (side^2 words each) and pts (t.ball entries).
template <class G>
GM_HD_INLINE Vec3 voxel_normal(const G& g, const G& surf, const NormalTables& t, Index3 v, uint64_t* occ,
                               uint64_t* srf, uint64_t* inner, normal_detail::Off* pts) {
  gather_ball(g, surf, t, v, occ, srf);
  return ball_normal(t, occ, srf, inner, pts);
}

}  // namespace graspmap
