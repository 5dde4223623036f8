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

#include "ball_memo.hpp"
#include "prepare_passes.hpp"

#include "graspmap/core/cancel.hpp"
#include "graspmap/normal_core.hpp"
#include "graspmap/core/parallel_error.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace graspmap {

using namespace normal_detail;

const char* normal_estimator_name() { return "pca-surface-ball"; }

int normal_radius(const NormalParams& p) { return std::clamp(p.radius, kMinRadius, kMaxRadius); }

std::map<std::string, double> normal_estimator_params(const NormalParams& p) {
  return {{"radius", double(normal_radius(p))},
          {"refinements", double(kRefinements)},
          {"slab_first", kSlab0},
          {"slab", kSlab1},
          {"line_variance", kLineVariance},
          {"sign_epsilon", kSignEpsilon},
          {"sheet_offset", kSheetOffset}};
}

Vec3 undefined_normal() { return undefined_normal_hd(); }

NormalTableData::NormalTableData(int r) {
  const int side = 2 * r + 1;
  ball_mask.assign(size_t(side * side), 0u);
  uint32_t ball = 0;
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        const int row = (y + r) + (z + r) * side;
        if (x * x + y * y + z * z <= r * r) {
          if (!ball_mask[size_t(row)]) ball_rows.push_back(uint16_t(row));
          ball_mask[size_t(row)] |= uint64_t(1) << (x + r);
          view.ball_y[z + r] = int8_t(std::max<int>(view.ball_y[z + r], y));
          ++ball;
        }
      }
  for (int t = 0; t < 3; ++t)
    for (int c = -r; c <= r; ++c)
      // Nearest, halves away from the centre on both sides (std::round): a mirrored
      // neighbourhood hides the mirrored voxels, so that a mirror image
      // of a shape gets the mirror image of its normals.
      view.hide_at[t][c + r] = uint8_t(int(std::round(0.25 * (t + 1) * c)) + r);
  view.r = r;
  view.side = side;
  view.ball = ball;
  view.slices = 0;
  while ((2 * r) >> view.slices) ++view.slices;
  view.ball_mask = ball_mask.data();
}

namespace {

// normal_of (the gather, the memo and ball_normal, all inlined) compiled
// twice, for the baseline x86-64 and with the POPCNT instruction (GCC
// function multiversioning, picked at load time): the occupied-voxel sums
// are popcounts, a libgcc call without it. Only POPCNT:
// the double maths keeps the baseline's SSE2 instructions, hence its bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define GM_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#else
#define GM_POPCNT_CLONES
#endif

template <class View>
GM_POPCNT_CLONES Vec3 normal_of(const View& g, const View& surf, const NormalTables& t, Index3 v, uint64_t* rows,
                                Off* pts, normal_memo::BallMemo& memo) {
  const size_t n = size_t(t.side * t.side);
  uint64_t *occ = rows, *srf = rows + n, *inner = rows + 2 * n;
  gather_ball(g, surf, t, v, occ, srf);
  if (const Vec3* seen = memo.find(occ, srf)) return *seen;
  const Vec3 normal = ball_normal(t, occ, srf, inner, pts);
  memo.keep(normal);
  return normal;
}

// The surface voxels' bits in `surf` (a blank grid of the occupancy's
// layout), set by the run's threads (on a large grid) a run of whole layers
// each: rows of different layers are different words in both layouts, so
// no two threads write one word, and a surface voxel's brick is one of the
// occupancy's bricks, which blank_like keeps (the sparse grid adds none here).
template <class G>
void mark_surface(G& surf, const std::vector<Index3>& voxels) {
  const int64_t n = int64_t(voxels.size());
  const int threads = prepare_passes::on_threads(surf.bytes()) ? omp_get_max_threads() : 1;
  const int64_t parts = std::min<int64_t>(n, int64_t(threads) * 4);
  // Part p starts at the first voxel of the layer holding voxel n p / parts.
  auto start = [&](int64_t p) -> int64_t {
    if (p <= 0) return 0;
    if (p >= parts) return n;
    const int32_t k = voxels[size_t(n * p / parts)].k;
    return std::lower_bound(voxels.begin(), voxels.end(), k, [](const Index3& v, int32_t x) { return v.k < x; }) -
           voxels.begin();
  };
#pragma omp parallel for schedule(dynamic, 1) if (threads > 1)
  for (int64_t p = 0; p < parts; ++p)
    for (int64_t v = start(p), e = start(p + 1); v < e; ++v) {
      const Index3& x = voxels[size_t(v)];
      surf.set(x.i, x.j, x.k);
    }
}

}  // namespace

template <class G>
void estimate_normals(const G& g, Surface& s, const NormalParams& p) {
  // The surface voxels as a second bit grid of the same layout, so that a
  // row of the neighbourhood is one word like the occupancy.
  require_memory(g.bytes(), "the surface mask for normal estimation");
  G surf = G::blank_like(g);
  mark_surface(surf, s.voxels);
  const NormalTableData tables(normal_radius(p));
  const NormalTables& t = tables.view;
  const auto gv = g.view(), sv = surf.view();
  if (!p.only) s.normals.assign(s.voxels.size(), undefined_normal());
  const int64_t count = int64_t(s.voxels.size());
  ParallelError error;  // parallel_error.hpp: a failed allocation leaves the region as an exception
#pragma omp parallel
  {
    // This thread's scratch: the cube's rows, and the ball's surface voxels.
    std::vector<uint64_t> rows;
    std::vector<Off> pts;
    std::unique_ptr<normal_memo::BallMemo> memo;
    error.run(-1, [&] {
      rows.resize(size_t(3 * t.side * t.side));
      pts.resize(t.ball);
      memo = std::make_unique<normal_memo::BallMemo>(tables);
    });
#pragma omp for schedule(dynamic, 1024)
    for (int64_t idx = 0; idx < count; ++idx) {
      if (error.failed() || cancelled(p.cancel)) continue;  // failed or interrupted: skip the rest promptly
      if (p.only && !(*p.only)[size_t(idx)]) continue;
      s.normals[size_t(idx)] = normal_of(gv, sv, t, s.voxels[size_t(idx)], rows.data(), pts.data(), *memo);
    }
  }
  error.rethrow();
}

template void estimate_normals<OccupancyGrid>(const OccupancyGrid&, Surface&, const NormalParams&);
template void estimate_normals<SparseGrid>(const SparseGrid&, Surface&, const NormalParams&);

void estimate_normals(const Grid& g, Surface& s, const NormalParams& p) {
  g.visit([&](const auto& x) { estimate_normals(x, s, p); });
}

}  // namespace graspmap
