// Mass properties of voxels (core): analytic boxes and bars off the origin,
// overlapping boxes counted once, and a brute-force sum over the cubes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "graspmap/core/mass_properties.hpp"
#include "sim_test_shapes.hpp"

namespace graspmap {
namespace {

using sim::test::add_block;
using sim::test::block_target;

void expect_near_rel(double a, double b, double rel, const char* what) {
  EXPECT_NEAR(a, b, rel * std::max(std::fabs(b), 1e-300)) << what;
}

TEST(MassProperties, SolidBoxOffTheOriginIsAnalytic) {
  const double h = 0.01;
  // 7 x 3 x 12 voxels from voxel (5, -9, 20): 7 x 3 x 12 cm, centred at (8.5, -7.5, 26) cm.
  const VoxelSet box = block_target(h, 5, -9, 20, 12, -6, 32);
  const MassProperties m = mass_properties(VoxelRuns(box), h, std::nullopt, 200);
  const double a = 0.07, b = 0.03, c = 0.12, mass = 200 * a * b * c;
  expect_near_rel(m.volume, a * b * c, 1e-14, "volume");
  expect_near_rel(m.mass, mass, 1e-14, "mass");
  expect_near_rel(m.centre_of_mass.x, 0.085, 1e-14, "x");
  expect_near_rel(m.centre_of_mass.y, -0.075, 1e-14, "y");
  expect_near_rel(m.centre_of_mass.z, 0.26, 1e-14, "z");
  expect_near_rel(m.inertia[0][0], mass / 12 * (b * b + c * c), 1e-12, "Ixx");
  expect_near_rel(m.inertia[1][1], mass / 12 * (a * a + c * c), 1e-12, "Iyy");
  expect_near_rel(m.inertia[2][2], mass / 12 * (a * a + b * b), 1e-12, "Izz");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) {
        EXPECT_NEAR(m.inertia[i][j], 0, 1e-15 * m.inertia[0][0]) << i << j;
      }
}

TEST(MassProperties, GivenMassScalesTheInertia) {
  const double h = 0.005;
  const VoxelSet bar = block_target(h, -100, 3, 3, 100, 5, 4);  // 1 m x 1 cm x 5 mm
  const MassProperties m = mass_properties(VoxelRuns(bar), h, 3.0, 200);
  EXPECT_EQ(m.mass, 3.0);
  expect_near_rel(m.inertia[1][1], 3.0 / 12 * (1.0 + 0.005 * 0.005), 1e-12, "Iyy of a thin bar");
  EXPECT_NEAR(m.centre_of_mass.x, 0, 1e-15);
}

TEST(MassProperties, OverlappingBoxesCountEachVoxelOnce) {
  const double h = 0.01;
  VoxelSet once = block_target(h, 0, 0, 0, 4, 4, 4);
  VoxelSet twice = once;
  add_block(twice, 1, 1, 1, 3, 3, 3);  // inside the first
  add_block(twice, 0, 0, 0, 4, 4, 4);
  const MassProperties a = mass_properties(VoxelRuns(once), h, std::nullopt, 200);
  const MassProperties b = mass_properties(VoxelRuns(twice), h, std::nullopt, 200);
  EXPECT_EQ(a.mass, b.mass);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.centre_of_mass[i], b.centre_of_mass[i]);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(a.inertia[i][j], b.inertia[i][j]);
  }
}

// An L of two bars and a cube apart: the sum over every voxel cube of its own
// inertia (m h^2 / 6 about each axis) and the parallel-axis term.
TEST(MassProperties, MatchesTheSumOverTheVoxelCubes) {
  const double h = 0.02;
  VoxelSet set = block_target(h, -3, 0, 1, 5, 2, 3);
  add_block(set, -3, 2, 1, -1, 9, 3);
  add_block(set, 10, 10, -7, 11, 11, -6);
  const VoxelRuns runs(set);
  const MassProperties m = mass_properties(runs, h, 5.0, 200);
  const double mv = 5.0 / double(runs.voxel_count());
  Vec3 com;
  for (const VoxelRun& r : runs.runs())
    for (int32_t i = r.i0; i < r.i1; ++i) com = com + (1.0 / double(runs.voxel_count())) * voxel_centre(Index3{i, r.j, r.k}, h);
  double inertia[3][3] = {};
  for (const VoxelRun& r : runs.runs())
    for (int32_t i = r.i0; i < r.i1; ++i) {
      const Vec3 d = voxel_centre(Index3{i, r.j, r.k}, h) - com;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          inertia[a][b] += mv * ((a == b ? dot(d, d) + h * h / 6 : 0) - d[a] * d[b]);
    }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(m.centre_of_mass[a], com[a], 1e-14);
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(m.inertia[a][b], inertia[a][b], 1e-12 * inertia[0][0]) << a << b;
  }
}

TEST(MassProperties, RefusesNoVoxelsAndNonPositiveMass) {
  const VoxelSet cube = block_target(0.01, 0, 0, 0, 2, 2, 2);
  EXPECT_THROW(mass_properties(VoxelRuns(VoxelSet{}), 0.01, std::nullopt, 200), std::runtime_error);
  EXPECT_THROW(mass_properties(VoxelRuns(cube), 0.01, 0.0, 200), std::runtime_error);
  EXPECT_THROW(mass_properties(VoxelRuns(cube), 0.01, -1.0, 200), std::runtime_error);
  EXPECT_THROW(mass_properties(VoxelRuns(cube), 0.01, std::nullopt, std::nan("")), std::runtime_error);
  try {
    mass_properties(VoxelRuns(cube), 0.01, -2.0, 200);
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "the target's mass must be finite and > 0 kg (got -2)");
  }
}

TEST(VoxelRuns, MergesOverlapsAndFindsRows) {
  VoxelSet set = block_target(0.01, 0, 0, 0, 3, 1, 1);
  add_block(set, 2, 0, 0, 6, 1, 1);
  add_block(set, 8, 0, 0, 9, 1, 1);
  const VoxelRuns runs(set);
  ASSERT_EQ(runs.runs().size(), 2u);
  EXPECT_EQ(runs.voxel_count(), 7u);
  EXPECT_TRUE(runs.occupied({5, 0, 0}));
  EXPECT_FALSE(runs.occupied({6, 0, 0}));
  EXPECT_FALSE(runs.occupied({0, 1, 0}));
  auto [first, last] = runs.row(0, 0);
  EXPECT_EQ(last - first, 2);
}

}  // namespace
}  // namespace graspmap
