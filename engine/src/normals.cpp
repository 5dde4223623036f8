// Inward surface normals (spec section 2): PCA of the surface voxels in a
// ball around each surface voxel, oriented by the centre of volume.
//
// Why not the spec's starting recipe (centre of volume alone): on a one-voxel
// sheet both sides are symmetric, the centre of volume carries no direction
// and the digitisation steps dominate. The surface voxels of a patch, on the
// other hand, lie on a plane on every shape we care about, so their least-
// squares plane gives the direction and the occupied voxels only the sign.
//
// Every sum is over integer voxel offsets, accumulated in int64: exact, hence
// independent of the order of accumulation and of the thread count. Only the
// final covariance and the 3x3 eigen decomposition are in double.
#include "graspmap/normals.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace graspmap {

namespace {

constexpr int kMaxRadius = 31;  // a ball row spans 2r+1 <= 63 bits: one word
constexpr int kSeedRadius = 2;  // first plane: small enough not to see a 6h plate's far face
// Half-thickness (voxels) of the slab kept about the plane, per refinement.
constexpr double kSlabs[] = {1.5, 1.0};
constexpr int kRefinements = int(sizeof kSlabs / sizeof kSlabs[0]);
constexpr double kLineVariance = 0.5;
constexpr double kSignEpsilon = 0.05;  // |offset . n| below this: sign by convention

// Bits [a, a+len) of a row (local voxel indices, may stick out of [0, nx)),
// bit 0 of the result is voxel a. len <= 63.
inline uint64_t row_bits(const uint64_t* r, int64_t a, int64_t len, int64_t nx, int64_t wpr) {
  if (!r) return 0;
  int64_t lo = std::max<int64_t>(a, 0), hi = std::min<int64_t>(a + len - 1, nx - 1);
  if (lo > hi) return 0;
  int64_t w = lo >> 6, off = lo & 63;
  uint64_t v = r[w] >> off;
  if (off && w + 1 < wpr) v |= r[w + 1] << (64 - off);
  int64_t n = hi - lo + 1;  // <= 63
  v &= (uint64_t(1) << n) - 1u;
  return v << (lo - a);
}

struct Off {
  int x, y, z;  // voxel offset from the voxel whose normal is estimated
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
  return {{"radius", double(std::clamp(p.radius, 1, kMaxRadius))},
          {"seed_radius", double(std::min(std::clamp(p.radius, 1, kMaxRadius), kSeedRadius))},
          {"refinements", double(kRefinements)},
          {"slab", kSlabs[kRefinements - 1]},
          {"line_variance", kLineVariance},
          {"sign_epsilon", kSignEpsilon}};
}

Vec3 undefined_normal() { return {0.0, 0.0, 1.0}; }

void estimate_normals(const OccupancyGrid& g, Surface& s, const NormalParams& p) {
  const int r = std::clamp(p.radius, 1, kMaxRadius);
  const int r0 = std::min(r, kSeedRadius);
  const GridShape& sh = g.shape();
  const int64_t nx = sh.nx, wpr = sh.words_per_row();

  // The surface voxels as a second bit grid of the same layout, so that a ball
  // row of them is one word like the occupancy.
  require_memory(g.bytes(), "the surface mask for normal estimation");
  OccupancyGrid surf(g.leaf(), sh);
  for (const Index3& v : s.voxels) surf.set(v.i, v.j, v.k);

  // Ball rows: (dj, dk, half-width in i), |d|^2 <= r^2.
  struct BallRow {
    int dj, dk, w;
  };
  std::vector<BallRow> ball;
  for (int dk = -r; dk <= r; ++dk)
    for (int dj = -r; dj <= r; ++dj) {
      int rem = r * r - dj * dj - dk * dk;
      if (rem < 0) continue;
      int w = 0;
      while ((w + 1) * (w + 1) <= rem) ++w;
      ball.push_back({dj, dk, w});
    }

  s.normals.assign(s.voxels.size(), undefined_normal());
  const int64_t count = int64_t(s.voxels.size());
#pragma omp parallel
  {
    std::vector<Off> pts;  // this thread's scratch: surface voxel offsets in the ball
#pragma omp for schedule(dynamic, 1024)
    for (int64_t idx = 0; idx < count; ++idx) {
      const Index3 v = s.voxels[size_t(idx)];
      const int64_t li = int64_t(v.i) - sh.min.i;
      int64_t on = 0, ox = 0, oy = 0, oz = 0;  // occupied voxels: centre of volume
      pts.clear();
      for (const BallRow& b : ball) {
        const int64_t a = li - b.w, len = 2 * b.w + 1;
        uint64_t o = row_bits(g.row(v.j + b.dj, v.k + b.dk), a, len, nx, wpr);
        int64_t c = 0;  // counted in the loop: no popcount instruction in the baseline ISA
        while (o) {
          ox += int64_t(__builtin_ctzll(o)) - b.w;
          o &= o - 1;
          ++c;
        }
        on += c;
        oy += b.dj * c;
        oz += b.dk * c;
        uint64_t m = row_bits(surf.row(v.j + b.dj, v.k + b.dk), a, len, nx, wpr);
        while (m) {
          pts.push_back({int(__builtin_ctzll(m)) - b.w, b.dj, b.dk});
          m &= m - 1;
        }
      }
      // Drop the surface voxels hidden behind material: those whose segment
      // to v crosses an interior voxel (sampled at 1/4, 1/2, 3/4). They are
      // the far face of a plate; the near face and the two faces of a wall
      // too thin to have an interior remain.
      size_t kept = 0;
      for (const Off& o : pts) {
        bool hidden = false;
        for (int t = 1; t <= 3 && !hidden; ++t)  // round(t/4 * o), exactly, in integers
          hidden = interior(v, (t * o.x + 2) >> 2, (t * o.y + 2) >> 2, (t * o.z + 2) >> 2);
        if (!hidden) pts[kept++] = o;
      }
      pts.resize(kept);
      Fit f = fit_plane(pts, [](Off) { return true; });
      if (!f.ok) continue;  // isolated voxel, line: undefined
      // Refine on the whole ball, keeping only the voxels within a slab about
      // the current plane: on a plate the far face is outside the slab, on a
      // curved surface the slab follows the surface.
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
      // the voxel, so that on a sheet, where every occupied voxel is a surface
      // voxel, the offset vanishes whatever the digitisation and the fixed
      // convention decides: first component with |c| > 1e-9 positive. The
      // sheet's normals then agree with each other instead of flipping with
      // the voxel's side of the digital plane.
      const double don = double(on);
      const Vec3 cov{double(ox) / don, double(oy) / don, double(oz) / don};
      const double side = dot(nv, cov - f.c);
      bool flip;
      if (std::fabs(side) >= kSignEpsilon) {
        flip = side < 0;
      } else {
        flip = false;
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

}  // namespace graspmap
