// The mass properties summed from a grid's words (grid_moments.hpp) on
// asymmetric sets of overlapping boxes, both layouts and several thread
// counts: bit for bit those of the sorted voxel runs (VoxelRuns), and close
// to a brute-force sum over every distinct voxel's cube integrals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <tuple>

#include "graspmap/core/mass_properties.hpp"
#include "graspmap/core/voxel_runs.hpp"
#include "graspmap/grid_layout.hpp"
#include "graspmap/grid_moments.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

// Overlapping boxes around negative and positive indices: rows longer than
// a word, boxes across the 64 x 8 x 8 bricks, a long arm along +x and a
// short one along -y, so that no axis is a symmetry and every product of
// inertia is non-zero.
VoxelSet asymmetric_set(uint32_t seed) {
  std::mt19937 rng(seed);
  VoxelSet s;
  s.leaf = 0.004;
  auto box = [&](Index3 lo, uint32_t x, uint32_t y, uint32_t z) { test::add_voxel_box(s, lo, x, y, z); };
  box({-40, -7, -5}, 230, 9, 6);   // the long arm
  box({-40, -30, -5}, 12, 31, 17);  // the short arm, overlapping it
  for (int b = 0; b < 60; ++b)
    box({int32_t(rng() % 260) - 70, int32_t(rng() % 50) - 31, int32_t(rng() % 30) - 13}, 1 + rng() % 90,
        1 + rng() % 7, 1 + rng() % 5);
  return s;
}

Grid built(const VoxelSet& set, GridLayout layout) {
  LayoutPlan plan = plan_layout(set, 3, layout, 0);
  return build_layout(set, plan);
}

void expect_same_bits(const MassProperties& a, const MassProperties& b, const std::string& what) {
  EXPECT_EQ(std::memcmp(&a.mass, &b.mass, sizeof a.mass), 0) << what;
  EXPECT_EQ(std::memcmp(&a.volume, &b.volume, sizeof a.volume), 0) << what;
  for (int i = 0; i < 3; ++i) {
    const double ca = a.centre_of_mass[i], cb = b.centre_of_mass[i];
    EXPECT_EQ(std::memcmp(&ca, &cb, sizeof ca), 0) << what << " axis " << i;
  }
  EXPECT_EQ(std::memcmp(a.inertia, b.inertia, sizeof a.inertia), 0) << what;
}

// Every distinct voxel once, its cube [i, i + 1) h integrated on its own:
// int x = (i + 1/2) h^4, int x^2 = (i^2 + i + 1/3) h^5, int x y = (i + 1/2)(j + 1/2) h^5.
MassProperties brute_force(const VoxelSet& set, double density) {
  std::set<std::tuple<int32_t, int32_t, int32_t>> voxels;
  for (const VoxelBox& b : set.boxes)
    for (uint32_t dk = 0; dk < b.size[2]; ++dk)
      for (uint32_t dj = 0; dj < b.size[1]; ++dj)
        for (uint32_t di = 0; di < b.size[0]; ++di)
          voxels.insert({b.min.i + int32_t(di), b.min.j + int32_t(dj), b.min.k + int32_t(dk)});
  using Real = long double;
  const Real h = set.leaf;
  Real n = 0, s[3] = {}, ss[3][3] = {};
  for (const auto& [i, j, k] : voxels) {
    const Real x[3] = {Real(i), Real(j), Real(k)};
    n += 1;
    for (int a = 0; a < 3; ++a) {
      s[a] += x[a] + 0.5L;
      for (int b = 0; b < 3; ++b) ss[a][b] += a == b ? x[a] * x[a] + x[a] + 1.0L / 3 : (x[a] + 0.5L) * (x[b] + 0.5L);
    }
  }
  MassProperties m;
  m.volume = double(n * h * h * h);
  m.mass = density * m.volume;
  Real c[3];
  for (int a = 0; a < 3; ++a) c[a] = s[a] / n;
  m.centre_of_mass = {double(c[0] * h), double(c[1] * h), double(c[2] * h)};
  Real central[3][3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) central[a][b] = (ss[a][b] - n * c[a] * c[b]) * Real(m.mass) / n * h * h;
  const Real trace = central[0][0] + central[1][1] + central[2][2];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m.inertia[a][b] = double(a == b ? trace - central[a][a] : -central[a][b]);
  return m;
}

TEST(GridMoments, SameBitsAsTheVoxelRunsOnBothLayoutsAndAnyThreadCount) {
  for (uint32_t seed : {3u, 17u, 101u}) {
    const VoxelSet set = asymmetric_set(seed);
    const MassProperties runs = mass_properties(VoxelRuns(set), set.leaf, std::nullopt, 2700);
    const Index3 corner = bounds_of(set).lo;
    for (GridLayout layout : {GridLayout::Dense, GridLayout::Sparse}) {
      const Grid g = built(set, layout);
      ASSERT_EQ(g.layout(), layout);
      for (int threads : {1, 2, 3, 7}) {
        const VoxelMoments m = occupied_moments(g, corner, threads);
        EXPECT_EQ(uint64_t(m.volume), g.count_all());
        expect_same_bits(mass_properties(m, corner, set.leaf, std::nullopt, 2700), runs,
                         "seed " + std::to_string(seed) + (layout == GridLayout::Dense ? " dense" : " sparse") +
                             " threads " + std::to_string(threads));
      }
    }
  }
}

TEST(GridMoments, AgreesWithABruteForceSumOverEveryVoxel) {
  const VoxelSet set = asymmetric_set(5);
  const MassProperties want = brute_force(set, 900);
  const Index3 corner = bounds_of(set).lo;
  for (GridLayout layout : {GridLayout::Dense, GridLayout::Sparse}) {
    const MassProperties got = mass_properties(occupied_moments(built(set, layout), corner, 2), corner, set.leaf,
                                               std::nullopt, 900);
    EXPECT_NEAR(got.volume, want.volume, 1e-13 * want.volume);
    EXPECT_NEAR(got.mass, want.mass, 1e-13 * want.mass);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(got.centre_of_mass[a], want.centre_of_mass[a], 1e-12);
    const double scale = want.inertia[0][0] + want.inertia[1][1] + want.inertia[2][2];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) EXPECT_NEAR(got.inertia[a][b], want.inertia[a][b], 1e-11 * scale) << a << b;
  }
  // The shape is asymmetric: every product of inertia is well away from 0.
  for (int p : {1, 2, 5}) EXPECT_GT(std::fabs(want.inertia[p / 3][p % 3]), 1e-3 * want.inertia[2][2]);
}

TEST(GridMoments, AGivenMassOverridesTheDensity) {
  const VoxelSet set = asymmetric_set(9);
  const Index3 corner = bounds_of(set).lo;
  const MassProperties m =
      mass_properties(occupied_moments(built(set, GridLayout::Dense), corner, 1), corner, set.leaf, 3.5, 2700);
  EXPECT_EQ(m.mass, 3.5);
  expect_same_bits(m, mass_properties(VoxelRuns(set), set.leaf, 3.5, 2700), "mass 3.5");
}

}  // namespace
