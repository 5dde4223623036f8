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

// Bits [a, a+len) of a row of either layout (local voxel indices, may stick
// out of [0, nx)), bit 0 of the result is voxel a. len <= 63.
template <class Row>
GM_HD_INLINE uint64_t row_bits(const Row& r, int64_t a, int64_t len, int64_t nx, int64_t wpr) {
  if (!r) return 0;
  int64_t lo = hd_max<int64_t>(a, 0), hi = hd_min<int64_t>(a + len - 1, nx - 1);
  if (lo > hi) return 0;
  int64_t w = lo >> 6, off = lo & 63;
  uint64_t v = row_word(r, w) >> off;
  if (off && w + 1 < wpr) v |= row_word(r, w + 1) << (64 - off);
  int64_t n = hi - lo + 1;  // <= 63
  v &= (uint64_t(1) << n) - 1u;
  return v << (lo - a);
}

struct Off {
  int x, y, z;   // voxel offset from the voxel whose normal is estimated
  bool visible;  // no interior voxel between it and that voxel
};

struct Fit {
  bool ok = false;  // false: fewer than 3 voxels, or collinear ones
  Vec3 c, n;        // centroid and unit normal (smallest-eigenvalue eigenvector)
};

// Least-squares plane of the kept offsets. Integer moments are exact, so the
// covariance does not depend on the order of accumulation.
template <class Keep>
GM_HD inline Fit fit_plane(const Off* pts, uint32_t count, Keep keep) {
  int64_t n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
  for (uint32_t q = 0; q < count; ++q) {
    const Off& o = pts[q];
    if (!keep(o)) continue;
    const int64_t x = o.x, y = o.y, z = o.z;
    ++n;
    sx += x;
    sy += y;
    sz += z;
    sxx += x * x;
    syy += y * y;
    szz += z * z;
    sxy += x * y;
    sxz += x * z;
    syz += y * z;
  }
  Fit f;
  if (n < 3) return f;
  const double dn = double(n);
  f.c = {double(sx) / dn, double(sy) / dn, double(sz) / dn};
  // n times the covariance: S2 - s s^T / n.
  Eigen::Matrix3d c;
  c(0, 0) = double(sxx) - double(sx) * f.c.x;
  c(1, 1) = double(syy) - double(sy) * f.c.y;
  c(2, 2) = double(szz) - double(sz) * f.c.z;
  c(0, 1) = c(1, 0) = double(sxy) - double(sx) * f.c.y;
  c(0, 2) = c(2, 0) = double(sxz) - double(sx) * f.c.z;
  c(1, 2) = c(2, 1) = double(syz) - double(sy) * f.c.z;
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

}  // namespace normal_detail

// A voxel of the neighbourhood cube: bit `bit` of cube row `row`.
struct CubeSample {
  uint16_t row, bit;
};

// The estimator's tables for one radius, as plain data: the cube [-r, r]^3
// is side^2 rows of side = 2r+1 bits, bit x+r of row (y+r)+(z+r)*side being
// offset (x, y, z); ball_mask[row] marks |d|^2 <= r^2; hide[3 * (row*side +
// bit) + t] are the voxels containing t' d (t' = 1/4, 1/2, 3/4), whose being
// interior hides offset d from the centre.
struct NormalTables {
  int r = 5, side = 11;
  const uint64_t* ball_mask = nullptr;  // side^2
  const CubeSample* hide = nullptr;     // 3 side^3
  uint32_t ball = 0;                    // offsets in the ball: the capacity `pts` needs
};

// The fixed unit vector of voxels without a defined normal (normals.hpp).
GM_HD_INLINE Vec3 undefined_normal_hd() { return {0.0, 0.0, 1.0}; }

// The inward normal of surface voxel v of grid g, `surf` being the grid of
// the same layout holding the surface voxels only. Scratch: occ, srf, inner
// (side^2 words each) and pts (t.ball entries).
template <class G>
GM_HD inline Vec3 voxel_normal(const G& g, const G& surf, const NormalTables& t, Index3 v, uint64_t* occ,
                               uint64_t* srf, uint64_t* inner, normal_detail::Off* pts) {
  using namespace normal_detail;
  const int r = t.r, side = t.side;
  const GridShape& sh = g.shape();
  const int64_t nx = sh.nx, wpr = sh.words_per_row();
  const int64_t i0 = int64_t(v.i) - sh.min.i - r;  // local index of the cube's x = -r
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y) {
      const int row = (y + r) + (z + r) * side;
      occ[row] = row_bits(g.row(v.j + y, v.k + z), i0, side, nx, wpr);
      srf[row] = row_bits(surf.row(v.j + y, v.k + z), i0, side, nx, wpr);
      inner[row] = occ[row] & ~srf[row];
    }
  int64_t on = 0, ox = 0, oy = 0, oz = 0;  // occupied voxels in the ball: centre of volume
  uint32_t np = 0;
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y) {
      const int row = (y + r) + (z + r) * side;
      uint64_t o = occ[row] & t.ball_mask[row];
      int64_t c = 0;  // counted in the loop: no popcount instruction in the baseline ISA
      while (o) {
        ox += int64_t(lowest_bit(o)) - r;
        o &= o - 1;
        ++c;
      }
      on += c;
      oy += y * c;
      oz += z * c;
      // Surface voxels hidden behind an interior voxel (the far face of
      // a plate) are left out; the near face, and both faces of a wall
      // too thin to have an interior, remain.
      uint64_t m = srf[row] & t.ball_mask[row];
      while (m) {
        const int bit = lowest_bit(m);
        m &= m - 1;
        const CubeSample* h = t.hide + 3 * (int64_t(row) * side + bit);
        bool hidden = false;
        for (int q = 0; q < 3; ++q) hidden = hidden || ((inner[h[q].row] >> h[q].bit) & 1u);
        pts[np++] = {bit - r, y, z, !hidden};
      }
    }
  Fit f = fit_plane(pts, np, [](const Off& o) { return o.visible; });
  if (!f.ok) return undefined_normal_hd();  // isolated voxel, line: undefined
  // Refine on all the ball's surface voxels within a slab about the
  // current plane: the far face of a plate stays outside it.
  for (int it = 0; it < kRefinements; ++it) {
    const Fit cur = f;
    const double slab = it == 0 ? kSlab0 : kSlab1;
    auto in_slab = [&cur, slab](const Off& o) {
      double dist = (double(o.x) - cur.c.x) * cur.n.x + (double(o.y) - cur.c.y) * cur.n.y +
                    (double(o.z) - cur.c.z) * cur.n.z;
      return std::fabs(dist) <= slab;
    };
    Fit refined = fit_plane(pts, np, in_slab);
    if (!refined.ok) break;  // the slab cut a strip out of a curved patch
    f = refined;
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

}  // namespace graspmap
