// The mesh voxeliser's inside/outside by the generalised winding number
// (docs/readers.md, "Meshes: the occupancy rule"): meshes built here with
// cracks and holes keep their volume, open ones (a box without its lid, a
// bowl) stay open, a self-intersecting mesh gives the union, the hierarchical
// evaluation agrees with the direct sum of solid angles, the voxels do not
// depend on the thread count, and the working memory follows the surface.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <tuple>

#include "graspmap/grid.hpp"
#include "graspmap/io/mesh.hpp"
#include "graspmap/io/winding.hpp"
#include "mesh_builder.hpp"

using namespace graspmap;
using namespace graspmap::io;

namespace {

const double kPi = 3.14159265358979323846;

using Builder = test::MeshBuilder;

// Box [lo, hi] with outward faces, each cut into n x n quads (two triangles
// each). Each face is inset by `gap` from the box's edges (a crack of that
// width along all 12 edges, as where a CAD export's faces do not meet);
// keep(face, a, b, t) == false punches triangle t of quad (a, b) of a face
// (face = 2 * axis + side).
template <class Keep>
TriMesh box(Vec3 lo, Vec3 hi, int n, double gap, Keep keep) {
  Builder b;
  for (int ax = 0; ax < 3; ++ax)
    for (int side = 0; side < 2; ++side) {
      const int p = (ax + 1) % 3, q = (ax + 2) % 3;
      const double c = side ? hi[ax] : lo[ax];
      for (int a = 0; a < n; ++a)
        for (int bq = 0; bq < n; ++bq) {
          auto P = [&](int x, int y) {
            double r[3];
            r[ax] = c;
            r[p] = lo[p] + gap + (hi[p] - lo[p] - 2 * gap) * x / n;
            r[q] = lo[q] + gap + (hi[q] - lo[q] - 2 * gap) * y / n;
            return Vec3{r[0], r[1], r[2]};
          };
          Vec3 quad[4] = {P(a, bq), P(a + 1, bq), P(a + 1, bq + 1), P(a, bq + 1)};
          if (!side) std::swap(quad[1], quad[3]);
          const uint32_t i0 = b.v(quad[0]), i1 = b.v(quad[1]), i2 = b.v(quad[2]), i3 = b.v(quad[3]);
          if (keep(2 * ax + side, a, bq, 0)) b.tri(i0, i1, i2);
          if (keep(2 * ax + side, a, bq, 1)) b.tri(i0, i2, i3);
        }
    }
  return b.m;
}
TriMesh closed_box(Vec3 lo, Vec3 hi, int n = 4) {
  return box(lo, hi, n, 0, [](int, int, int, int) { return true; });
}

struct Vox {
  std::set<std::tuple<int, int, int>> cells;
  VoxelizeStats st;
};

Vox voxelize(const TriMesh& m, double h) {
  Vox v;
  VoxelizeOptions o;
  o.leaf = h;
  v.st = voxelize_mesh(m, o, [&](const Index3& a, uint32_t len) {
    for (uint32_t i = 0; i < len; ++i) v.cells.insert({a.i + int(i), a.j, a.k});
  });
  EXPECT_EQ(v.cells.size(), v.st.occupied);
  return v;
}

const Vec3 kLo{0.0123, 0.0123, 0.0123}, kHi{0.4123, 0.4123, 0.4123};  // a 40 cm cube off the grid

bool in_box_cells(const std::tuple<int, int, int>& c) {  // the cells the closed cube touches (1..41)
  auto in = [](int x) { return x >= 1 && x <= 41; };
  return in(std::get<0>(c)) && in(std::get<1>(c)) && in(std::get<2>(c));
}

}  // namespace

// A 40 cm cube at 1 cm whose surface has cracks and holes keeps at least 97% of
// the closed cube's voxels (41^3 = 68,921, every cell the closed cube touches),
// and nothing outside the cube's cells. The cracks along all 12 edges are what
// the 6-ray parity vote and its sky test lost (1.5 cm: 86% kept, 2 cm: 80%,
// 3 cm: all of the inside dropped as an open region).
TEST(MeshWinding, CrackedAndHoledSolidsKeepTheirVolume) {
  const double h = 0.01;
  const Vox closed = voxelize(closed_box(kLo, kHi, 12), h);
  ASSERT_EQ(closed.st.occupied, 41u * 41 * 41);
  struct Case {
    const char* name;
    TriMesh mesh;
  };
  uint64_t state = 12345;
  auto scatter = [&state](int, int, int, int) {  // 2% of the triangles punched, pseudo-randomly
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 33) / double(1ull << 31) >= 0.02;
  };
  // Six 6.7 cm square holes, one per face, none facing another.
  const int holes[6][2] = {{2, 3}, {7, 6}, {4, 8}, {1, 1}, {8, 2}, {5, 5}};
  auto punched = [&holes](int f, int a, int b, int) {
    return !(a >= holes[f][0] && a < holes[f][0] + 2 && b >= holes[f][1] && b < holes[f][1] + 2);
  };
  auto all = [](int, int, int, int) { return true; };
  Case cases[] = {{"edge cracks 1.5 cm", box(kLo, kHi, 12, 0.015, all)},
                  {"edge cracks 2 cm", box(kLo, kHi, 12, 0.02, all)},
                  {"six holes", box(kLo, kHi, 12, 0, punched)},
                  {"2% of the triangles punched", box(kLo, kHi, 12, 0, scatter)}};
  for (const Case& c : cases) {
    const Vox v = voxelize(c.mesh, h);
    uint64_t outside = 0;
    for (const auto& cell : v.cells) outside += !in_box_cells(cell);
    std::printf("%s: %llu of %llu voxels kept (%.2f%%), %llu shell, %llu inside, %llu open dropped, %llu queries\n",
                c.name, (unsigned long long)v.st.occupied, (unsigned long long)closed.st.occupied,
                100.0 * double(v.st.occupied) / double(closed.st.occupied), (unsigned long long)v.st.shell,
                (unsigned long long)v.st.inside, (unsigned long long)v.st.open_voxels,
                (unsigned long long)v.st.winding_queries);
    EXPECT_GE(double(v.st.occupied), 0.97 * double(closed.st.occupied)) << c.name;
    EXPECT_EQ(outside, 0u) << c.name;
  }
}

// A box without its lid and a hemispherical bowl: w exceeds 0.5 in part of
// their cavities (the walls cover more than half of what a point there sees),
// but the mean over the cavity stays below 0.86 (0.82 for this box), so it is dropped: the cavity
// voxels are empty, only the shell is left.
TEST(MeshWinding, OpenBoxAndBowlStayOpen) {
  const double h = 0.01;
  {
    const TriMesh open = box(kLo, kHi, 12, 0, [](int f, int, int, int) { return f != 5; });
    const Vox v = voxelize(open, h);
    std::printf("open box: %llu shell, %llu inside, %llu open voxels dropped\n", (unsigned long long)v.st.shell,
                (unsigned long long)v.st.inside, (unsigned long long)v.st.open_voxels);
    EXPECT_EQ(v.st.inside, 0u);
    EXPECT_GT(v.st.open_voxels, 30000u);  // the cavity was above 0.5 in places, and dropped
  }
  {
    Builder b;
    const int rings = 32, seg = 96;
    const double R = 0.3;
    auto P = [&](int r, int s) {
      const double th = 0.5 * kPi * r / rings, ph = 2 * kPi * s / seg;
      return Vec3{0.0031 + R * std::sin(th) * std::cos(ph), -0.0017 + R * std::sin(th) * std::sin(ph),
                  0.3043 - R * std::cos(th)};
    };
    for (int r = 0; r < rings; ++r)
      for (int s = 0; s < seg; ++s) {
        const uint32_t a = b.v(P(r, s)), c = b.v(P(r + 1, s)), d = b.v(P(r + 1, s + 1)), e = b.v(P(r, s + 1));
        b.tri(a, c, d);
        if (r > 0) b.tri(a, d, e);
      }
    const Vox v = voxelize(b.m, h);
    std::printf("bowl: %llu shell, %llu inside, %llu open voxels dropped\n", (unsigned long long)v.st.shell,
                (unsigned long long)v.st.inside, (unsigned long long)v.st.open_voxels);
    EXPECT_LT(double(v.st.inside), 0.02 * double(v.st.shell));
  }
}

// Two closed boxes that overlap, as one self-intersecting mesh (w = 2 where
// they overlap): the union of the two boxes voxelised apart.
TEST(MeshWinding, SelfIntersectingMeshGivesTheUnion) {
  const double h = 0.01;
  const TriMesh a = closed_box({0.0123, 0.0123, 0.0123}, {0.3123, 0.2123, 0.2123});
  const TriMesh b = closed_box({0.1577, 0.1077, 0.0577}, {0.2577, 0.4077, 0.3577});
  Builder both;
  both.append(a);
  both.append(b);
  const Vox va = voxelize(a, h), vb = voxelize(b, h), vu = voxelize(both.m, h);
  std::set<std::tuple<int, int, int>> want = va.cells;
  want.insert(vb.cells.begin(), vb.cells.end());
  EXPECT_EQ(vu.cells, want);
  // And one of them turned inside out (w = 1 - 1 = 0 where they overlap): the
  // overlap is enclosed, so still solid.
  Builder flipped;
  flipped.append(a);
  TriMesh bf = b;
  for (auto& t : bf.triangles) std::swap(t[1], t[2]);
  flipped.append(bf);
  EXPECT_EQ(voxelize(flipped.m, h).cells, want);
}

// The hierarchical evaluation against the direct sum of solid angles (van
// Oosterom-Strackee) at 3000 points around a sphere, a cracked box and an open
// dish, at least 0.005 from every triangle: within 0.08 (beta = 2, second order;
// the worst, inside the sphere, where its clusters' errors add up, is 0.06),
// and the same side of 0.5 wherever the direct sum is farther than that from 0.5.
TEST(MeshWinding, HierarchicalEvaluationMatchesTheDirectSum) {
  Builder b;
  {  // a sphere
    const int slices = 48, stacks = 24;
    std::vector<uint32_t> idx;
    for (int s = 0; s <= stacks; ++s)
      for (int l = 0; l < slices; ++l) {
        const double th = kPi * s / stacks, ph = 2 * kPi * l / slices;
        idx.push_back(b.v({0.6 + 0.2 * std::sin(th) * std::cos(ph), 0.2 * std::sin(th) * std::sin(ph), 0.2 * std::cos(th)}));
      }
    auto at = [&](int s, int l) { return idx[size_t(s * slices + (l % slices))]; };
    for (int s = 0; s < stacks; ++s)
      for (int l = 0; l < slices; ++l) {
        if (s > 0) b.tri(at(s, l), at(s + 1, l), at(s, l + 1));
        if (s + 1 < stacks) b.tri(at(s, l + 1), at(s + 1, l), at(s + 1, l + 1));
      }
  }
  const size_t sphere_triangles = b.m.triangles.size();
  b.append(box({-0.2, -0.2, -0.2}, {0.2, 0.2, 0.2}, 10, 0.01, [](int f, int a, int, int) { return !(f == 1 && a == 4); }));
  {  // an open parabolic dish
    const int rings = 16, seg = 48;
    auto P = [&](int r, int s) {
      const double rho = 0.3 * r / rings, ph = 2 * kPi * s / seg;
      return Vec3{rho * std::cos(ph), 0.7 + rho * std::sin(ph), 0.1 * (rho / 0.3) * (rho / 0.3)};
    };
    for (int r = 0; r < rings; ++r)
      for (int s = 0; s < seg; ++s) {
        const uint32_t a = b.v(P(r, s)), c = b.v(P(r + 1, s)), d = b.v(P(r + 1, s + 1)), e = b.v(P(r, s + 1));
        b.tri(a, c, d);
        if (r > 0) b.tri(a, d, e);
      }
  }
  std::vector<Vec3> corners;
  for (const auto& t : b.m.triangles)
    for (int v = 0; v < 3; ++v) corners.push_back(b.m.vertices[t[size_t(v)]]);
  const WindingNumber wn(corners);
  // Distance from q to the nearest triangle, bounded below by the distance to
  // its nearest corner or edge-free plane projection (exact enough to keep
  // points off the surface).
  auto near_surface = [&](const Vec3& q) {
    for (size_t t = 0; t < corners.size(); t += 3) {
      const Vec3 a = corners[t], bb = corners[t + 1], c = corners[t + 2];
      Vec3 lo{std::min({a.x, bb.x, c.x}) - 0.005, std::min({a.y, bb.y, c.y}) - 0.005, std::min({a.z, bb.z, c.z}) - 0.005};
      Vec3 hi{std::max({a.x, bb.x, c.x}) + 0.005, std::max({a.y, bb.y, c.y}) + 0.005, std::max({a.z, bb.z, c.z}) + 0.005};
      if (q.x < lo.x || q.y < lo.y || q.z < lo.z || q.x > hi.x || q.y > hi.y || q.z > hi.z) continue;
      const Vec3 n = normalized(cross(bb - a, c - a));
      if (std::fabs(dot(n, q - a)) < 0.005) return true;
    }
    return false;
  };
  uint64_t state = 7;
  auto uni = [&state](double lo, double hi) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * double(state >> 11) / double(1ull << 53);
  };
  const double kTol = 0.08;
  double worst = 0, sum_err = 0;
  int tested = 0, sides = 0;
  while (tested < 3000) {
    const Vec3 q{uni(-0.5, 1.0), uni(-0.5, 1.1), uni(-0.4, 0.4)};
    if (near_surface(q)) continue;
    ++tested;
    const double fast = wn(q), exact = wn.exact(q);
    worst = std::max(worst, std::fabs(fast - exact));
    sum_err += std::fabs(fast - exact);
    if (std::fabs(std::fabs(exact) - 0.5) > kTol) {
      ++sides;
      EXPECT_EQ(std::fabs(fast) > 0.5, std::fabs(exact) > 0.5) << q.x << " " << q.y << " " << q.z;
    }
  }
  std::printf("%d points (%d away from the 0.5 level): |fast - exact| worst %.2e, mean %.2e; %zu triangles, %zu nodes\n",
              tested, sides, worst, sum_err / tested, wn.triangles(), wn.nodes());
  EXPECT_LT(worst, kTol);
  // The sphere alone, a closed surface: 1 inside, 0 outside, to rounding.
  const WindingNumber sphere(std::vector<Vec3>(corners.begin(), corners.begin() + long(3 * sphere_triangles)));
  EXPECT_NEAR(sphere.exact({0.6, 0, 0}), 1.0, 1e-9);
  EXPECT_NEAR(sphere.exact({0.6, 0, 0.5}), 0.0, 1e-9);
  EXPECT_NEAR(sphere({0.6, 0, 0}), 1.0, kTol);
  // One triangle's solid angle: an octant (pi / 2) seen from the corner of the cube.
  EXPECT_NEAR(triangle_solid_angle({1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(triangle_solid_angle({1, 0, 0}, {0, 0, 1}, {0, 1, 0}), -0.5 * kPi, 1e-12);
}

// The same voxels, counts and regions with 1, 2 and 3 threads.
TEST(MeshWinding, VoxelsDoNotDependOnTheThreadCount) {
  const double h = 0.01;
  Builder b;
  b.append(box(kLo, kHi, 12, 0.02, [](int, int, int, int) { return true; }));
  b.append(box({0.5, 0.1, 0.1}, {0.9, 0.3, 0.3}, 8, 0, [](int f, int, int, int) { return f != 1; }));
  const int before = omp_get_max_threads();
  std::set<std::tuple<int, int, int>> first;
  VoxelizeStats st0;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    const Vox v = voxelize(b.m, h);
    if (threads == 1) {
      first = v.cells, st0 = v.st;
      continue;
    }
    EXPECT_EQ(v.cells, first) << threads << " threads";
    EXPECT_EQ(v.st.inside, st0.inside);
    EXPECT_EQ(v.st.open_regions, st0.open_regions);
    EXPECT_EQ(v.st.open_voxels, st0.open_voxels);
    EXPECT_EQ(v.st.pocket_voxels, st0.pocket_voxels);
    EXPECT_EQ(v.st.winding_queries, st0.winding_queries);
  }
  omp_set_num_threads(before);
}

// Two 10 cm cubes 20 m apart at 1 cm: a 2000^3 bounding range (8e9 voxels,
// 3 GB as three dense bits per voxel) classified within a 256 MiB budget,
// because only the bricks the surface touches hold bits.
TEST(MeshWinding, MemoryFollowsTheSurface) {
  Builder b;
  b.append(closed_box({0.0123, 0.0123, 0.0123}, {0.1123, 0.1123, 0.1123}));
  b.append(closed_box({19.9023, 19.9023, 19.9023}, {20.0023, 20.0023, 20.0023}));
  set_memory_budget(uint64_t(256) << 20);
  Vox v;
  try {
    v = voxelize(b.m, 0.01);
  } catch (...) {
    set_memory_budget(0);
    throw;
  }
  set_memory_budget(0);
  EXPECT_EQ(v.st.occupied, 2u * 11 * 11 * 11);
  EXPECT_LT(v.st.work_bytes, uint64_t(256) << 20);
  std::printf("%lld x %lld x %lld voxels, %llu bricks, %llu on the surface, %s estimated, %.2f s\n",
              (long long)v.st.nx, (long long)v.st.ny, (long long)v.st.nz, (unsigned long long)v.st.bricks,
              (unsigned long long)v.st.surface_bricks, format_bytes(v.st.work_bytes).c_str(), v.st.seconds);
}

// A triangle 10^12 times longer than the median one (a fuzzed STL) is cut
// into a bounded number of pieces: the split checks its cap per piece, and
// its limit grows quickly on each retry. Before, the one triangle split until
// memory ran out.
TEST(MeshWinding, OneHugeTriangleAmongTinyOnesSplitsBoundedly) {
  std::vector<Vec3> corners;
  for (int i = 0; i < 9; ++i) {
    const double x = i * 1e-3;
    corners.push_back({x, 0, 0});
    corners.push_back({x + 1e-6, 0, 0});
    corners.push_back({x, 1e-6, 0});
  }
  corners.push_back({0, 0, 1});
  corners.push_back({1e6, 0, 1});
  corners.push_back({0, 1e6, 1});
  const io::WindingNumber w(corners);
  EXPECT_GE(w.triangles(), 10u);
  EXPECT_LE(w.triangles(), 8u * 10u + 65536u);
  // Seen from just below its middle, the huge triangle covers almost half the sphere.
  EXPECT_NEAR(w.exact(Vec3{1e3, 1e3, 1 - 1e-3}), 0.5, 1e-3);

  // The median triangle far below the precision of the large one's
  // coordinates: halving stops where a midpoint rounds to an end of its
  // edge (before, that branch split forever and its stack ran out of memory).
  std::vector<Vec3> fine;
  for (int i = 0; i < 9; ++i) {
    const double x = i * 1e-30;
    fine.push_back({x, 0, 0});
    fine.push_back({x + 1e-31, 0, 0});
    fine.push_back({x, 1e-31, 0});
  }
  fine.push_back({1, 1, 1});
  fine.push_back({2, 1, 1});
  fine.push_back({1, 2, 1});
  const io::WindingNumber wf(fine);
  EXPECT_GE(wf.triangles(), 10u);
  EXPECT_LE(wf.triangles(), 8u * 10u + 65536u);
}
