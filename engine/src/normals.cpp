// Inward surface normals (spec section 2): PCA of the surface voxels in a
// ball around each surface voxel, oriented by the centre of volume.
//
// Why not the spec's starting recipe (centre of volume alone): on a one-voxel
// sheet both sides are symmetric, the centre of volume carries no direction
// and the digitisation steps dominate. The surface voxels of a patch, on the
// other hand, lie on a plane on every shape we care about, so their least-
// squares plane gives the direction and the occupied voxels only the sign.
//
// Steps, per surface voxel v, in voxel units:
//  1. the least-squares plane (smallest-eigenvalue eigenvector) of the
//     surface voxels in the ball |d| <= radius, less those hidden behind an
//     interior voxel: the far face of a plate, which would tilt the plane;
//  2. twice: the plane of the ball's surface voxels within a slab about the
//     current plane (half-thickness 1.5, then 1.0): it keeps to the near
//     face and follows a curved surface better than the whole ball does;
//  3. the sign, from the centre of volume of the occupied voxels in the ball.
// Measured (tests/unit/test_normals.cpp, radius 5): sphere of radius 30h mean
// 1.0 deg, p95 2.0; 6h plates 0.9 / 2.7; one-voxel sheets 0.5 / 0.9. The
// spec's recipe: 4.1 / 8.1 on the sphere, median 35 on sheets.
//
// Every sum is over integer voxel offsets, accumulated in int64: exact, hence
// independent of the order of accumulation and of the thread count. Only the
// final covariance and the 3x3 eigen decomposition are in double.
#include "graspmap/normals.hpp"

#include "graspmap/cancel.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace graspmap {

namespace {

constexpr int kMinRadius = 2;   // below, the ball is too small for a plane fit
constexpr int kMaxRadius = 31;  // a cube row spans 2r+1 <= 63 bits: one word
// Half-thickness (voxels) of the slab kept about the plane, per refinement.
constexpr double kSlabs[] = {1.5, 1.0};
constexpr int kRefinements = int(sizeof kSlabs / sizeof kSlabs[0]);
constexpr double kLineVariance = 0.5;
constexpr double kSignEpsilon = 0.05;  // material offset from the surface layer: none below
constexpr double kSheetOffset = 0.75;  // voxel offset from a one-voxel sheet's plane: <= ~0.6

// Bits [a, a+len) of a row of either layout (local voxel indices, may stick
// out of [0, nx)), bit 0 of the result is voxel a. len <= 63.
template <class Row>
inline uint64_t row_bits(const Row& r, int64_t a, int64_t len, int64_t nx, int64_t wpr) {
  if (!r) return 0;
  int64_t lo = std::max<int64_t>(a, 0), hi = std::min<int64_t>(a + len - 1, nx - 1);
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
Fit fit_plane(const std::vector<Off>& pts, Keep keep) {
  int64_t n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
  for (const Off& o : pts) {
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

}  // namespace

const char* normal_estimator_name() { return "pca-surface-ball"; }

std::map<std::string, double> normal_estimator_params(const NormalParams& p) {
  return {{"radius", double(std::clamp(p.radius, kMinRadius, kMaxRadius))},
          {"refinements", double(kRefinements)},
          {"slab_first", kSlabs[0]},
          {"slab", kSlabs[kRefinements - 1]},
          {"line_variance", kLineVariance},
          {"sign_epsilon", kSignEpsilon},
          {"sheet_offset", kSheetOffset}};
}

Vec3 undefined_normal() { return {0.0, 0.0, 1.0}; }

template <class G>
void estimate_normals(const G& g, Surface& s, const NormalParams& p) {
  const int r = std::clamp(p.radius, kMinRadius, kMaxRadius);
  const GridShape& sh = g.shape();
  const int64_t nx = sh.nx, wpr = sh.words_per_row();

  // The surface voxels as a second bit grid of the same layout, so that a
  // row of the neighbourhood is one word like the occupancy.
  require_memory(g.bytes(), "the surface mask for normal estimation");
  G surf = G::blank_like(g);
  for (const Index3& v : s.voxels) surf.set(v.i, v.j, v.k);

  // The neighbourhood cube [-r, r]^3 is (2r+1)^2 rows of 2r+1 bits, bit x+r
  // of row (y+r)+(z+r)(2r+1) being offset (x, y, z). The ball |d|^2 <= r^2
  // is a mask per row. For each ball offset d, the three voxels containing
  // t d (t = 1/4, 1/2, 3/4) whose being interior hides d from the centre.
  const int side = 2 * r + 1;
  std::vector<uint64_t> ball_mask(size_t(side * side), 0u);
  struct Sample {
    uint16_t row, bit;
  };
  std::vector<std::array<Sample, 3>> hide(size_t(side * side * side));
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        const int row = (y + r) + (z + r) * side;
        if (x * x + y * y + z * z <= r * r) ball_mask[size_t(row)] |= uint64_t(1) << (x + r);
        std::array<Sample, 3>& h = hide[size_t(row * side + x + r)];
        for (int t = 0; t < 3; ++t) {
          auto at = [&](int c) { return int(std::floor(0.25 * (t + 1) * c + 0.5)) + r; };
          h[size_t(t)] = {uint16_t(at(y) + at(z) * side), uint16_t(at(x))};
        }
      }

  s.normals.assign(s.voxels.size(), undefined_normal());
  const int64_t count = int64_t(s.voxels.size());
#pragma omp parallel
  {
    // This thread's scratch: the cube's rows, and the ball's surface voxels.
    std::vector<uint64_t> occ(size_t(side * side)), srf(occ.size()), inner(occ.size());
    std::vector<Off> pts;
#pragma omp for schedule(dynamic, 1024)
    for (int64_t idx = 0; idx < count; ++idx) {
      if (cancelled(p.cancel)) continue;  // interrupted: skip the rest promptly
      const Index3 v = s.voxels[size_t(idx)];
      const int64_t i0 = int64_t(v.i) - sh.min.i - r;  // local index of the cube's x = -r
      for (int z = -r; z <= r; ++z)
        for (int y = -r; y <= r; ++y) {
          const size_t row = size_t((y + r) + (z + r) * side);
          occ[row] = row_bits(g.row(v.j + y, v.k + z), i0, side, nx, wpr);
          srf[row] = row_bits(surf.row(v.j + y, v.k + z), i0, side, nx, wpr);
          inner[row] = occ[row] & ~srf[row];
        }
      int64_t on = 0, ox = 0, oy = 0, oz = 0;  // occupied voxels in the ball: centre of volume
      pts.clear();
      for (int z = -r; z <= r; ++z)
        for (int y = -r; y <= r; ++y) {
          const size_t row = size_t((y + r) + (z + r) * side);
          uint64_t o = occ[row] & ball_mask[row];
          int64_t c = 0;  // counted in the loop: no popcount instruction in the baseline ISA
          while (o) {
            ox += int64_t(__builtin_ctzll(o)) - r;
            o &= o - 1;
            ++c;
          }
          on += c;
          oy += y * c;
          oz += z * c;
          // Surface voxels hidden behind an interior voxel (the far face of
          // a plate) are left out; the near face, and both faces of a wall
          // too thin to have an interior, remain.
          uint64_t m = srf[row] & ball_mask[row];
          while (m) {
            const int bit = __builtin_ctzll(m);
            m &= m - 1;
            const std::array<Sample, 3>& h = hide[row * size_t(side) + size_t(bit)];
            bool hidden = false;
            for (const Sample& q : h) hidden = hidden || ((inner[q.row] >> q.bit) & 1u);
            pts.push_back({bit - r, y, z, !hidden});
          }
        }
      Fit f = fit_plane(pts, [](Off o) { return o.visible; });
      if (!f.ok) continue;  // isolated voxel, line: undefined
      // Refine on all the ball's surface voxels within a slab about the
      // current plane: the far face of a plate stays outside it.
      for (int it = 0; it < kRefinements; ++it) {
        const Fit cur = f;
        const double slab = kSlabs[it];
        auto in_slab = [&cur, slab](Off o) {
          double dist = (double(o.x) - cur.c.x) * cur.n.x + (double(o.y) - cur.c.y) * cur.n.y +
                        (double(o.z) - cur.c.z) * cur.n.z;
          return std::fabs(dist) <= slab;
        };
        Fit refined = fit_plane(pts, in_slab);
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
      s.normals[size_t(idx)] = nv;
    }
  }
}

template void estimate_normals<OccupancyGrid>(const OccupancyGrid&, Surface&, const NormalParams&);
template void estimate_normals<SparseGrid>(const SparseGrid&, Surface&, const NormalParams&);

void estimate_normals(const Grid& g, Surface& s, const NormalParams& p) {
  g.visit([&](const auto& x) { estimate_normals(x, s, p); });
}

}  // namespace graspmap
