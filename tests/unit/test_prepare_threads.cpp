// The parts of a plan outside the sweep that run on the run's threads give
// the same result for any thread count, on grids below and above the size
// from which they are threaded: the surface (against a brute-force
// 26-neighbour test, both layouts), the normals (whose surface mask is set
// by whole layers per thread), the mass moments, and the best grasps
// (against a full sort of every candidate, many tied scores, a suppression
// radius that makes the walk go deep).
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <type_traits>

#include "graspmap/core/mass_properties.hpp"
#include "graspmap/core/voxel_runs.hpp"
#include "graspmap/grid_layout.hpp"
#include "graspmap/grid_moments.hpp"
#include "graspmap/normals.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/sparse_grid.hpp"
#include "graspmap/surface.hpp"
#include "graspmap/sweep.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

// Small cubes on a jittered lattice of one per 64 x 8 x 8 brick, and a few
// long bars: a grid of about 5 MiB in either layout, above the size from
// which the preparation's passes run on several threads.
VoxelSet spread_cubes(uint32_t seed) {
  std::mt19937 rng(seed);
  VoxelSet s;
  s.leaf = 0.01;
  auto box = [&](Index3 lo, uint32_t x, uint32_t y, uint32_t z) { test::add_voxel_box(s, lo, x, y, z); };
  for (int32_t k = -120; k < 120; k += 8)
    for (int32_t j = -120; j < 120; j += 8)
      for (int32_t i = -350; i < 350; i += 64)
        box({i + int32_t(rng() % 60), j + int32_t(rng() % 5), k + int32_t(rng() % 5)}, 1 + rng() % 4, 1 + rng() % 3,
            1 + rng() % 3);
  for (int b = 0; b < 6; ++b) box({-300 + 40 * b, -50 + 15 * b, -60 + 20 * b}, 400, 5 + b, 4);
  return s;
}

Grid built(const VoxelSet& set, GridLayout layout) {
  LayoutPlan plan = plan_layout(set, 2, layout, 0);
  return build_layout(set, plan);
}

struct Threads {
  int saved = omp_get_max_threads();
  explicit Threads(int n) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(saved); }
};

// Occupied voxels with a free one among their 26 neighbours, one by one.
std::vector<Index3> brute_surface(const Grid& grid) {
  std::vector<Index3> out;
  grid.visit([&](const auto& g) {
    const GridShape& s = g.shape();
    for (int32_t k = s.min.k; k < s.min.k + s.nz; ++k)
      for (int32_t j = s.min.j; j < s.min.j + s.ny; ++j)
        for (int32_t i = s.min.i; i < s.min.i + s.nx; ++i) {
          if (!g.occupied(i, j, k)) continue;
          bool free = false;
          for (int dk = -1; dk <= 1 && !free; ++dk)
            for (int dj = -1; dj <= 1 && !free; ++dj)
              for (int di = -1; di <= 1 && !free; ++di) free = !g.occupied(i + di, j + dj, k + dk);
          if (free) out.push_back({i, j, k});
        }
  });
  return out;
}

TEST(PrepareThreads, SurfaceIsTheBruteForceOneForAnyThreadCountOnBothLayouts) {
  for (const VoxelSet& set : {test::random_boxes(1, 50), test::random_boxes(23, 50), spread_cubes(4)}) {
    for (GridLayout layout : {GridLayout::Dense, GridLayout::Sparse}) {
      const Grid g = built(set, layout);
      const std::vector<Index3> want = brute_surface(g);
      ASSERT_GT(want.size(), 1000u);
      for (int threads : {1, 2, 3, 8}) {
        Threads use(threads);
        const Surface s = extract_surface(g);
        ASSERT_EQ(s.voxels.size(), want.size()) << threads;
        ASSERT_EQ(s.keys.size(), want.size()) << threads;
        for (size_t v = 0; v < want.size(); ++v) {
          ASSERT_TRUE(s.voxels[v] == want[v]) << "voxel " << v << " threads " << threads;
          ASSERT_EQ(s.keys[v], g.shape().linear(want[v].i, want[v].j, want[v].k));
        }
      }
    }
  }
}

TEST(PrepareThreads, NormalsAreTheSameBitsForAnyThreadCountOnBothLayouts) {
  for (const VoxelSet& set : {test::random_boxes(7, 50), spread_cubes(8)}) {
    const Grid sparse = built(set, GridLayout::Sparse), dense = built(set, GridLayout::Dense);
    ASSERT_EQ(sparse.layout(), GridLayout::Sparse);
    NormalParams np;
    Surface one;
    {
      Threads use(1);
      one = extract_surface(dense);
      estimate_normals(dense, one, np);
    }
    for (const Grid* g : {&dense, &sparse})
      for (int threads : {2, 5}) {
        Threads use(threads);
        Surface s = extract_surface(*g);
        estimate_normals(*g, s, np);
        ASSERT_EQ(s.normals.size(), one.normals.size());
        EXPECT_EQ(0, std::memcmp(s.normals.data(), one.normals.data(), s.normals.size() * sizeof(Vec3))) << threads;
      }
  }
}

TEST(PrepareThreads, MassMomentsOfALargeGridAreThoseOfTheVoxelRuns) {
  const VoxelSet set = spread_cubes(6);
  const Index3 corner = bounds_of(set).lo;
  const MassProperties want = mass_properties(VoxelRuns(set), set.leaf, std::nullopt, 1200);
  for (GridLayout layout : {GridLayout::Dense, GridLayout::Sparse}) {
    const Grid g = built(set, layout);
    for (int threads : {1, 2, 3}) {
      const MassProperties m =
          mass_properties(occupied_moments(g, corner, threads), corner, set.leaf, std::nullopt, 1200);
      EXPECT_EQ(0, std::memcmp(m.inertia, want.inertia, sizeof m.inertia)) << threads;
      const double c[3] = {m.centre_of_mass.x, m.centre_of_mass.y, m.centre_of_mass.z};
      const double w[3] = {want.centre_of_mass.x, want.centre_of_mass.y, want.centre_of_mass.z};
      EXPECT_EQ(0, std::memcmp(c, w, sizeof c)) << threads;
      EXPECT_EQ(m.volume, want.volume);
    }
  }
}

TEST(PrepareThreads, TheLargeTestGridsAreThreadedOnBothLayouts) {
  const VoxelSet set = spread_cubes(4);
  for (GridLayout layout : {GridLayout::Dense, GridLayout::Sparse})
    EXPECT_GE(built(set, layout).bytes(), uint64_t(4) << 20);  // prepare_passes.hpp's threshold
}

// The best grasps as the spec states them: every candidate above 0 sorted
// by score, then index, walked in that order with the suppression radius.
std::vector<Grasp> fully_sorted_grasps(const SweepResult& r, const std::vector<double>& scores, const Surface& s,
                                       double h, double standoff, uint32_t top_k, double nms, size_t& walked) {
  std::vector<uint64_t> all;
  for (uint64_t c = 0; c < scores.size(); ++c)
    if (scores[c] > 0) all.push_back(c);
  std::stable_sort(all.begin(), all.end(), [&](uint64_t a, uint64_t b) { return scores[a] > scores[b]; });
  std::vector<Grasp> kept;
  walked = 0;
  for (uint64_t c : all) {
    if (kept.size() >= top_k) break;
    ++walked;
    const uint32_t v = r.voxels[c / r.rolls], k = uint32_t(c % r.rolls);
    const Frame f = candidate_frame(voxel_centre(s.voxels[v], h), s.normals[v], standoff, k, r.rolls);
    bool near = false;
    for (const Grasp& g : kept) near = near || norm(f.o - g.frame.o) <= nms + 1e-6 * h;
    if (near) continue;
    Grasp g;
    g.candidate = c;
    g.surface_index = v;
    g.roll = k;
    g.score = scores[c];
    g.frame = f;
    kept.push_back(g);
  }
  return kept;
}

TEST(PrepareThreads, BestGraspsAreThoseOfAFullSort) {
  const VoxelSet set = test::random_boxes(11, 50);
  const Grid g = built(set, GridLayout::Dense);
  Surface s = extract_surface(g);
  estimate_normals(g, s, NormalParams{});
  SweepResult r;
  r.rolls = 4;
  for (uint32_t v = 0; v < s.voxels.size(); ++v) r.voxels.push_back(v);
  std::mt19937 rng(5);
  std::vector<double> scores(r.voxels.size() * r.rolls);
  // Few distinct values (ties broken by index), a tenth of them 0.
  for (double& x : scores) x = rng() % 10 == 0 ? 0.0 : double(1 + rng() % 7) / 8;
  size_t deepest = 0;  // candidates the walk looked at, at most
  for (uint32_t top : {1u, 10u, 300u, 5000u})
    for (double nms : {0.0, 0.03, 0.25}) {
      size_t walked = 0;
      const std::vector<Grasp> got = best_grasps(r, scores, s, set.leaf, 0.002, top, nms);
      const std::vector<Grasp> want = fully_sorted_grasps(r, scores, s, set.leaf, 0.002, top, nms, walked);
      deepest = std::max(deepest, walked);
      ASSERT_EQ(got.size(), want.size()) << top << " " << nms;
      for (size_t q = 0; q < want.size(); ++q) {
        EXPECT_EQ(got[q].candidate, want[q].candidate) << top << " " << nms << " #" << q;
        EXPECT_EQ(got[q].score, want[q].score);
      }
    }
  // Some walks went past several of best_grasps' blocks (the first holds
  // max(16 top_k, 1024) candidates) before their last grasp.
  EXPECT_GT(deepest, size_t(4 * 16 * 300));
}

}  // namespace
