// Mass properties (engine/core mass_properties) of solids with closed forms,
// at several leaves: an L-shaped union of two overlapping bars (its centre
// of mass off both bars' centres), exact at every leaf that resolves it; a
// cylinder, whose staircase boundary bounds the volume's error and whose
// inertia per unit mass converges to the closed form of a cylinder of the
// same volume as h^2 (measured at three leaves).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "graspmap/core/mass_properties.hpp"
#include "graspmap/core/voxel_runs.hpp"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap {
namespace {

void add_box(VoxelSet& s, Index3 lo, Index3 hi) {  // [lo, hi) in voxel indices
  VoxelBox b;
  b.min = lo;
  b.size[0] = uint32_t(hi.i - lo.i), b.size[1] = uint32_t(hi.j - lo.j), b.size[2] = uint32_t(hi.k - lo.k);
  s.boxes.push_back(b);
}

// A solid box [lo, hi] (metres) as mass, centre and inertia about its centre.
struct Solid {
  double m;
  double c[3];
  double I[3][3];
};
Solid box_solid(const double lo[3], const double hi[3], double density) {
  Solid s{};
  const double a = hi[0] - lo[0], b = hi[1] - lo[1], c = hi[2] - lo[2];
  s.m = density * a * b * c;
  for (int d = 0; d < 3; ++d) s.c[d] = (lo[d] + hi[d]) / 2;
  s.I[0][0] = s.m / 12 * (b * b + c * c);
  s.I[1][1] = s.m / 12 * (a * a + c * c);
  s.I[2][2] = s.m / 12 * (a * a + b * b);
  return s;
}
// The union of disjoint solids about its own centre of mass (parallel axes).
Solid combined(const std::vector<Solid>& parts) {
  Solid u{};
  for (const Solid& p : parts) u.m += p.m;
  for (int d = 0; d < 3; ++d) {
    for (const Solid& p : parts) u.c[d] += p.m * p.c[d];
    u.c[d] /= u.m;
  }
  for (const Solid& p : parts) {
    const double r[3] = {p.c[0] - u.c[0], p.c[1] - u.c[1], p.c[2] - u.c[2]};
    const double rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) u.I[a][b] += p.I[a][b] + p.m * ((a == b ? rr : 0) - r[a] * r[b]);
  }
  return u;
}

// Bar A: [0.1, 0.4] x [0, 0.1] x [0, 0.05]; bar B: [0.1, 0.2] x [0, 0.4] x
// [0, 0.05], overlapping A on [0.1, 0.2] x [0, 0.1]: the L is A plus B's part
// beyond A, [0.1, 0.2] x [0.1, 0.4] x [0, 0.05].
TEST(MassPropertiesAnalytic, LShapedUnionIsExactAtEveryLeaf) {
  const double density = 700;
  const double alo[3] = {0.1, 0, 0}, ahi[3] = {0.4, 0.1, 0.05};
  const double blo[3] = {0.1, 0.1, 0}, bhi[3] = {0.2, 0.4, 0.05};
  const Solid want = combined({box_solid(alo, ahi, density), box_solid(blo, bhi, density)});
  // Off both bars' centres, and off the union's bounding-box centre.
  ASSERT_GT(std::fabs(want.c[0] - 0.25), 0.01);
  ASSERT_GT(std::fabs(want.c[1] - 0.2), 0.01);
  for (double h : {0.05, 0.01, 0.0025}) {
    const int32_t n = int32_t(std::lround(0.05 / h));  // voxels per 5 cm
    VoxelSet s;
    s.leaf = h;
    add_box(s, {2 * n, 0, 0}, {8 * n, 2 * n, n});      // A
    add_box(s, {2 * n, 0, 0}, {4 * n, 8 * n, n});      // B, overlapping A
    const MassProperties m = mass_properties(VoxelRuns(s), h, std::nullopt, density);
    EXPECT_NEAR(m.mass, want.m, 1e-12 * want.m) << h;
    EXPECT_NEAR(m.volume, want.m / density, 1e-12 * want.m / density) << h;
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(m.centre_of_mass[a], want.c[a], 1e-12) << h << " axis " << a;
      for (int b = 0; b < 3; ++b)
        EXPECT_NEAR(m.inertia[a][b], want.I[a][b], 1e-11 * want.I[2][2]) << h << " I" << a << b;
    }
    EXPECT_GT(want.I[0][1], 0.01 * want.I[2][2]);  // the arms along +x and +y: -sum(m x y) > 0
  }
}

// A cylinder along z of radius R and length L, its axis through the lattice
// point (cx, cy) (a multiple of every leaf below), voxels whose centre lies
// inside the disk.
MassProperties cylinder(double h, double R, double L, double cx, double cy, double density) {
  const int32_t n = int32_t(std::lround(R / h)), nz = int32_t(std::lround(L / h));
  const int32_t ci = int32_t(std::lround(cx / h)), cj = int32_t(std::lround(cy / h));
  VoxelSet s;
  s.leaf = h;
  for (int32_t j = -n; j < n; ++j) {
    const double y = (j + 0.5) * h;
    int32_t i0 = 0;
    while (((i0 + 0.5) * h) * ((i0 + 0.5) * h) + y * y <= R * R) ++i0;  // first centre outside, i >= 0
    if (i0 == 0) continue;
    add_box(s, {ci - i0, cj + j, 3}, {ci + i0, cj + j + 1, 3 + nz});
  }
  return mass_properties(VoxelRuns(s), h, std::nullopt, density);
}

TEST(MassPropertiesAnalytic, CylinderConvergesToItsClosedFormAsHSquared) {
  const double R = 0.1, L = 0.2, cx = 0.04, cy = -0.02, density = 2700;
  const double leaves[3] = {R / 10, R / 20, R / 40};
  double shape_error[3];
  for (int q = 0; q < 3; ++q) {
    const double h = leaves[q];
    const MassProperties m = cylinder(h, R, L, cx, cy, density);
    const double volume = M_PI * R * R * L;
    // Each boundary cell of the disk lies within sqrt(2) h of the circle.
    EXPECT_LE(std::fabs(m.volume - volume), 2 * M_PI * R * std::sqrt(2.0) * h * L) << h;
    EXPECT_NEAR(m.mass, density * m.volume, 1e-12 * m.mass);
    // Symmetric about the axis and the mid-plane: exact up to rounding.
    EXPECT_NEAR(m.centre_of_mass.x, cx, 1e-13);
    EXPECT_NEAR(m.centre_of_mass.y, cy, 1e-13);
    EXPECT_NEAR(m.centre_of_mass.z, (3 + L / h / 2) * h, 1e-13);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (a != b) {
          EXPECT_NEAR(m.inertia[a][b], 0, 1e-12 * m.inertia[2][2]) << a << b;
        }
    // Against the closed form of the true cylinder, within the staircase.
    const double mass = density * volume;
    EXPECT_NEAR(m.inertia[2][2], mass * R * R / 2, 4 * std::sqrt(2.0) * h / R * mass * R * R / 2) << h;
    EXPECT_NEAR(m.inertia[0][0], mass * (3 * R * R + L * L) / 12, 4 * std::sqrt(2.0) * h / R * m.inertia[0][0]);
    EXPECT_NEAR(m.inertia[0][0], m.inertia[1][1], 1e-12 * m.inertia[0][0]);
    // Per unit mass, against the cylinder of the voxels' own volume: the
    // boundary's share left after the volume's.
    const double r2 = m.volume / (M_PI * L);
    shape_error[q] = std::fabs(m.inertia[2][2] / (m.mass * r2 / 2) - 1);
    EXPECT_NEAR(m.inertia[0][0] / m.mass, (3 * r2 + L * L) / 12, 1e-2 * m.inertia[0][0] / m.mass);
  }
  const double order = std::log2(shape_error[0] / shape_error[2]) / 2;
  std::printf("cylinder inertia error %.3g, %.3g, %.3g at h = R/10, R/20, R/40: order %.2f\n", shape_error[0],
              shape_error[1], shape_error[2], order);
  EXPECT_GT(order, 1.6);
  EXPECT_LT(order, 2.4);
}

}  // namespace
}  // namespace graspmap
