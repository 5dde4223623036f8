// Accuracy of the inward surface normals (spec section 2) on shapes voxelised
// here from their analytic definition, against the spec's thresholds.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <vector>

#include "graspmap/normals.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {
namespace {

constexpr double kH = 0.004;  // leaf size: any value, the estimator works in voxel units
constexpr double kPi = 3.14159265358979323846;

// A grid covering the voxels whose centres lie within `extent` (world units)
// of `centre` plus a margin of 4 voxels, filled where `inside(voxel centre)`.
OccupancyGrid voxelise(Vec3 centre, double extent, const std::function<bool(Vec3)>& inside) {
  const int64_t m = int64_t(std::ceil(extent / kH)) + 4;
  GridShape sh;
  sh.min = {int32_t(cell_of(centre.x, kH) - m), int32_t(cell_of(centre.y, kH) - m),
            int32_t(cell_of(centre.z, kH) - m)};
  sh.nx = sh.ny = sh.nz = 2 * m + 1;
  OccupancyGrid g(kH, sh);
  for (int32_t k = sh.min.k; k < sh.min.k + sh.nz; ++k)
    for (int32_t j = sh.min.j; j < sh.min.j + sh.ny; ++j)
      for (int32_t i = sh.min.i; i < sh.min.i + sh.nx; ++i)
        if (inside(voxel_centre(Index3{i, j, k}, kH))) g.set(i, j, k);
  return g;
}

// The surface of g with its normals (default parameters) on `threads` threads;
// *seconds, when given, receives the time of estimate_normals alone.
Surface surface_with_normals(const OccupancyGrid& g, int threads = 2, double* seconds = nullptr) {
  Surface s = extract_surface(g);
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  const double t0 = omp_get_wtime();
  estimate_normals(g, s, NormalParams{});
  if (seconds) *seconds = omp_get_wtime() - t0;
  omp_set_num_threads(before);
  return s;
}

struct Stats {
  double mean = 0, p95 = 0;
  size_t n = 0;
};
// Angles in degrees; p95 is the nearest-rank 95th percentile.
Stats stats(std::vector<double> a) {
  Stats st;
  st.n = a.size();
  if (a.empty()) return st;
  double sum = 0;
  for (double x : a) sum += x;
  st.mean = sum / double(a.size());
  std::sort(a.begin(), a.end());
  st.p95 = a[size_t(std::ceil(0.95 * double(a.size()))) - 1];
  return st;
}
double angle_deg(Vec3 a, Vec3 b, bool sign_free) {
  double c = dot(a, b);
  if (sign_free) c = std::fabs(c);
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
}

void check_unit(const Surface& s) {
  ASSERT_EQ(s.normals.size(), s.voxels.size());
  for (const Vec3& n : s.normals) {
    ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
    ASSERT_LT(std::fabs(norm(n) - 1.0), 1e-12);
  }
}

void report(const char* what, const Stats& st) {
  std::cout << "[normals] " << what << ": n=" << st.n << " mean=" << st.mean
            << " deg p95=" << st.p95 << " deg\n";
  ::testing::Test::RecordProperty(std::string(what) + "_mean_deg", std::to_string(st.mean));
  ::testing::Test::RecordProperty(std::string(what) + "_p95_deg", std::to_string(st.p95));
}

// Fixed pseudo-random orientations: mt19937's output sequence is fixed by the
// standard (the distributions are not, so they are not used).
struct Orientation {
  Vec3 n, u, v;  // plate normal and two in-plane axes, orthonormal
};
std::vector<Orientation> orientations(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  auto uni = [&rng] { return double(rng()) / 4294967296.0; };
  std::vector<Orientation> out;
  while (int(out.size()) < count) {
    double z = 2 * uni() - 1, phi = 2 * kPi * uni(), rho = std::sqrt(1 - z * z);
    Vec3 n{rho * std::cos(phi), rho * std::sin(phi), z};
    double big = std::max({std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)});
    if (big > 0.95) continue;  // not (nearly) axis aligned
    Vec3 a = std::fabs(n.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    Vec3 u0 = normalized(cross(n, a)), v0 = cross(n, u0);
    double t = 2 * kPi * uni();  // in-plane rotation of the plate's edges
    Vec3 u = std::cos(t) * u0 + std::sin(t) * v0;
    out.push_back({n, u, cross(n, u)});
  }
  return out;
}

// An off-lattice centre, so that no shape is symmetric on the grid.
Vec3 jitter_centre(uint32_t seed) {
  std::mt19937 rng(seed);
  return {double(rng() % 1000) / 1000.0 * kH, double(rng() % 1000) / 1000.0 * kH,
          double(rng() % 1000) / 1000.0 * kH};
}

TEST(Normals, NameAndParams) {
  EXPECT_STREQ(normal_estimator_name(), "pca-surface-ball");
  auto p = normal_estimator_params(NormalParams{});
  ASSERT_TRUE(p.count("radius"));
  EXPECT_EQ(p["radius"], double(NormalParams{}.radius));
  Vec3 u = undefined_normal();
  EXPECT_EQ(u.x, 0.0);
  EXPECT_EQ(u.y, 0.0);
  EXPECT_EQ(u.z, 1.0);
}

TEST(Normals, SphereRadius30) {
  const double R = 30 * kH;
  const Vec3 c = jitter_centre(7);
  OccupancyGrid g = voxelise(c, R, [&](Vec3 p) { return dot(p - c, p - c) <= R * R; });
  double dt = 0;
  Surface s = surface_with_normals(g, 1, &dt);
  check_unit(s);
  std::vector<double> err;
  for (size_t i = 0; i < s.voxels.size(); ++i)
    err.push_back(angle_deg(s.normals[i], normalized(c - voxel_centre(s.voxels[i], kH)), false));
  Stats st = stats(err);
  report("sphere30", st);
  std::cout << "[normals] sphere30: " << s.voxels.size() << " surface voxels, "
            << dt * 1e5 / double(s.voxels.size())
            << " s per 100k voxels on 1 thread (informative, not asserted)\n";
  EXPECT_LE(st.mean, 5.0);
  EXPECT_LE(st.p95, 10.0);
}

// Box plates, half-extent 18h in plane, thickness >= 6h, tilted at arbitrary
// angles; scored over surface voxels at least 3h (in plane) from the rim,
// which are exactly those on the two large faces.
TEST(Normals, ThickTiltedPlates) {
  const double A = 18 * kH;
  const auto ori = orientations(8, 12345);
  std::vector<double> all;
  for (size_t o = 0; o < ori.size(); ++o) {
    const Orientation& f = ori[o];
    const double half = (o < 6 ? 6.0 : 9.0) * kH / 2;  // six at 6h, two at 9h
    const Vec3 c = jitter_centre(100 + uint32_t(o));
    auto inside = [&](Vec3 p) {
      Vec3 d = p - c;
      return std::fabs(dot(d, f.u)) <= A && std::fabs(dot(d, f.v)) <= A &&
             std::fabs(dot(d, f.n)) <= half;
    };
    OccupancyGrid g = voxelise(c, std::sqrt(2 * A * A + half * half), inside);
    Surface s = surface_with_normals(g);
    check_unit(s);
    std::vector<double> err;
    for (size_t i = 0; i < s.voxels.size(); ++i) {
      Vec3 d = voxel_centre(s.voxels[i], kH) - c;
      if (A - std::fabs(dot(d, f.u)) < 3 * kH || A - std::fabs(dot(d, f.v)) < 3 * kH) continue;
      Vec3 inward = dot(d, f.n) > 0 ? -1.0 * f.n : f.n;
      err.push_back(angle_deg(s.normals[i], inward, false));
    }
    ASSERT_GT(err.size(), 500u);
    Stats so = stats(err);
    std::cout << "[normals] plate " << o << " thickness " << 2 * half / kH << "h: mean=" << so.mean
              << " p95=" << so.p95 << "\n";
    EXPECT_LE(so.mean, 3.0) << "plate " << o;
    EXPECT_LE(so.p95, 6.0) << "plate " << o;
    all.insert(all.end(), err.begin(), err.end());
  }
  Stats st = stats(all);
  report("plates", st);
  EXPECT_LE(st.mean, 3.0);
  EXPECT_LE(st.p95, 6.0);
}

// A naive digital plane of one voxel: the voxels whose centre lies within half
// a voxel of the plane measured along the dominant axis of its normal
// ([-h/2, h/2), exactly one voxel per column), in-plane half-extent A.
OccupancyGrid digital_sheet(const Orientation& f, Vec3 c, double A) {
  int a = 0;
  for (int b = 1; b < 3; ++b)
    if (std::fabs(f.n[b]) > std::fabs(f.n[a])) a = b;
  const double na = std::fabs(f.n[a]);
  return voxelise(c, std::sqrt(2.0) * A + kH, [&](Vec3 p) {
    Vec3 d = p - c;
    double t = dot(d, f.n) / na;  // offset from the plane along axis a
    return t >= -kH / 2 && t < kH / 2 && std::fabs(dot(d, f.u)) <= A &&
           std::fabs(dot(d, f.v)) <= A;
  });
}

TEST(Normals, OneVoxelTiltedSheets) {
  const double A = 18 * kH;
  const auto ori = orientations(8, 777);
  std::vector<double> all;
  for (size_t o = 0; o < ori.size(); ++o) {
    const Orientation& f = ori[o];
    const Vec3 c = jitter_centre(200 + uint32_t(o));
    OccupancyGrid g = digital_sheet(f, c, A);
    Surface s = surface_with_normals(g);
    check_unit(s);
    ASSERT_EQ(s.voxels.size(), g.count_all());  // every voxel of a sheet is surface
    std::vector<double> err;
    size_t agree = 0;  // same sign as the first normal scored: informative only
    for (size_t i = 0; i < s.voxels.size(); ++i) {
      Vec3 d = voxel_centre(s.voxels[i], kH) - c;
      if (A - std::fabs(dot(d, f.u)) < 3 * kH || A - std::fabs(dot(d, f.v)) < 3 * kH) continue;
      err.push_back(angle_deg(s.normals[i], f.n, true));
      if (dot(s.normals[i], f.n) > 0) ++agree;
    }
    ASSERT_GT(err.size(), 500u);
    Stats so = stats(err);
    std::cout << "[normals] sheet " << o << ": mean=" << so.mean << " p95=" << so.p95
              << " sign agreement=" << double(std::max(agree, err.size() - agree)) / double(err.size())
              << "\n";
    EXPECT_LE(so.mean, 10.0) << "sheet " << o;
    EXPECT_LE(so.p95, 25.0) << "sheet " << o;
    all.insert(all.end(), err.begin(), err.end());
  }
  Stats st = stats(all);
  report("sheets", st);
  EXPECT_LE(st.mean, 10.0);
  EXPECT_LE(st.p95, 25.0);
}

void expect_all_undefined(const OccupancyGrid& g, const char* what) {
  Surface s = surface_with_normals(g);
  ASSERT_EQ(s.voxels.size(), g.count_all()) << what;
  check_unit(s);
  const Vec3 u = undefined_normal();
  for (const Vec3& n : s.normals)
    EXPECT_TRUE(n.x == u.x && n.y == u.y && n.z == u.z)
        << what << ": (" << n.x << ", " << n.y << ", " << n.z << ")";
}

TEST(Normals, IsolatedVoxelAndLinesAreUndefined) {
  GridShape sh;
  sh.min = {-30, -30, -30};
  sh.nx = sh.ny = sh.nz = 61;
  {
    OccupancyGrid g(kH, sh);
    g.set(2, -3, 5);
    expect_all_undefined(g, "isolated voxel");
  }
  // Straight one-voxel lines: axis aligned, diagonal, and digital lines
  // (the rounded points of a tilted segment).
  const int dirs[][3] = {{1, 0, 0}, {0, 0, 1}, {1, 1, 0}, {1, -1, 1}, {5, 2, 0}, {7, -3, 2}};
  for (const auto& d : dirs) {
    OccupancyGrid g(kH, sh);
    int big = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
    for (int t = -20; t <= 20; ++t)
      g.set(int32_t(std::lround(double(t * d[0]) / big + 0.3)),
            int32_t(std::lround(double(t * d[1]) / big - 0.2)),
            int32_t(std::lround(double(t * d[2]) / big + 0.1)));
    std::string what = "line (" + std::to_string(d[0]) + "," + std::to_string(d[1]) + "," +
                       std::to_string(d[2]) + ")";
    expect_all_undefined(g, what.c_str());
  }
}

TEST(Normals, DeterministicAcrossThreadCounts) {
  const Vec3 c = jitter_centre(9);
  const double R = 30 * kH;
  const Orientation f = orientations(1, 4242)[0];
  std::vector<OccupancyGrid> grids;
  grids.push_back(voxelise(c, R, [&](Vec3 p) { return dot(p - c, p - c) <= R * R; }));
  grids.push_back(digital_sheet(f, c, 18 * kH));
  grids.push_back(voxelise(c, 20 * kH, [&](Vec3 p) {  // a 6h plate: the hidden-voxel path
    Vec3 d = p - c;
    return std::fabs(dot(d, f.u)) <= 12 * kH && std::fabs(dot(d, f.v)) <= 12 * kH &&
           std::fabs(dot(d, f.n)) <= 3 * kH;
  }));
  for (const OccupancyGrid& g : grids) {
    Surface s1 = surface_with_normals(g, 1);
    for (int threads : {2, 3}) {
      Surface s2 = surface_with_normals(g, threads);
      ASSERT_EQ(s1.normals.size(), s2.normals.size());
      EXPECT_EQ(0, std::memcmp(s1.normals.data(), s2.normals.data(),
                               s1.normals.size() * sizeof(Vec3)))
          << threads << " threads";
    }
  }
}

// A mirror image of a shape (a lattice mirror: x -> -x maps centre i to
// -1 - i; likewise y and z; or y and z swapped) gets the mirror image of
// its normals, to the last few bits of the eigen solve: the hidden-voxel
// test rounds its samples symmetrically. Span templates share their rows
// between such voxels (span_template.hpp), so the tolerance is theirs.
TEST(Normals, MirrorImagesGetMirroredNormals) {
  const Orientation f = orientations(1, 77)[0];
  const Vec3 c{3.3 * kH, -2.1 * kH, 1.7 * kH};
  // A ball with a tilted 6h plate through it, off the mirror planes.
  auto shape = [&](Vec3 p) {
    const Vec3 d = p - c;
    const bool ball = dot(d, d) <= (9 * kH) * (9 * kH);
    const bool plate = std::fabs(dot(d, f.u)) <= 16 * kH && std::fabs(dot(d, f.v)) <= 11 * kH &&
                       std::fabs(dot(d, f.n)) <= 3 * kH;
    return ball || plate;
  };
  struct Mirror {
    const char* name;
    std::function<Vec3(Vec3)> apply;
    std::function<Index3(Index3)> index;
  };
  const std::vector<Mirror> mirrors = {
      {"x", [](Vec3 p) { return Vec3{-p.x, p.y, p.z}; }, [](Index3 v) { return Index3{-1 - v.i, v.j, v.k}; }},
      {"y", [](Vec3 p) { return Vec3{p.x, -p.y, p.z}; }, [](Index3 v) { return Index3{v.i, -1 - v.j, v.k}; }},
      {"z", [](Vec3 p) { return Vec3{p.x, p.y, -p.z}; }, [](Index3 v) { return Index3{v.i, v.j, -1 - v.k}; }},
      {"y <-> z", [](Vec3 p) { return Vec3{p.x, p.z, p.y}; }, [](Index3 v) { return Index3{v.i, v.k, v.j}; }},
  };
  const Surface a = surface_with_normals(voxelise(Vec3{0, 0, 0}, 30 * kH, shape));
  for (const Mirror& m : mirrors) {
    SCOPED_TRACE(m.name);
    const Surface b = surface_with_normals(voxelise(Vec3{0, 0, 0}, 30 * kH, [&](Vec3 p) { return shape(m.apply(p)); }));
    ASSERT_EQ(a.voxels.size(), b.voxels.size());
    std::map<std::array<int32_t, 3>, Vec3> normal_of;
    for (size_t q = 0; q < b.voxels.size(); ++q) normal_of[{b.voxels[q].i, b.voxels[q].j, b.voxels[q].k}] = b.normals[q];
    double worst = 0;
    for (size_t q = 0; q < a.voxels.size(); ++q) {
      const Index3 w = m.index(a.voxels[q]);
      auto it = normal_of.find({w.i, w.j, w.k});
      ASSERT_NE(it, normal_of.end()) << "voxel " << q << " has no mirror image on the surface";
      const Vec3 want = m.apply(a.normals[q]);
      worst = std::max({worst, std::fabs(it->second.x - want.x), std::fabs(it->second.y - want.y),
                        std::fabs(it->second.z - want.z)});
    }
    EXPECT_LE(worst, 1e-14);
  }
}

}  // namespace
}  // namespace graspmap
