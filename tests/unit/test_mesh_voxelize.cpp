// Meshes, binvox and point clouds as targets (docs/readers.md):
// analytic meshes made here voxelise to the expected volume, a sheet to one
// voxel layer, a holed cube to a solid; a mesh and an octree built by the same
// rule give the same map; real scans and Cassini end to end (skipped, with a
// message, when ../shared/data is absent); every bad input is one line and a
// non-zero exit.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/stat.h>

#include "graspmap/io/cloud.hpp"
#include "graspmap/io/mesh.hpp"
#include "run_cli.hpp"
#include "shared_data.hpp"
#include "mesh_builder.hpp"

using graspmap::test::have_shared;
using graspmap::test::shared;
using graspmap::test::shared_root;

using namespace graspmap;
using namespace graspmap::io;

namespace {

const double kPi = 3.14159265358979323846;



using Builder = test::MeshBuilder;

// Axis-aligned box [lo, hi]; the faces on +x and +y get a square hole of side
// `hole` at their centre when hole > 0 (each face split 3 x 3, centre left out).
TriMesh box_mesh(Vec3 lo, Vec3 hi, double hole = 0) {
  Builder b;
  for (int ax = 0; ax < 3; ++ax)
    for (int side = 0; side < 2; ++side) {
      int p = (ax + 1) % 3, q = (ax + 2) % 3;
      double c = side ? hi[ax] : lo[ax];
      bool holed = hole > 0 && side == 1 && ax < 2;
      std::vector<double> ps{lo[p], hi[p]}, qs{lo[q], hi[q]};
      if (holed) {
        double mp = (lo[p] + hi[p]) / 2, mq = (lo[q] + hi[q]) / 2;
        ps = {lo[p], mp - hole / 2, mp + hole / 2, hi[p]};
        qs = {lo[q], mq - hole / 2, mq + hole / 2, hi[q]};
      }
      for (size_t a = 0; a + 1 < ps.size(); ++a)
        for (size_t bq = 0; bq + 1 < qs.size(); ++bq) {
          if (holed && a == 1 && bq == 1) continue;
          auto P = [&](double x, double y) {
            Vec3 r;
            double* rr[3] = {&r.x, &r.y, &r.z};
            *rr[ax] = c, *rr[p] = x, *rr[q] = y;
            return r;
          };
          b.quad(P(ps[a], qs[bq]), P(ps[a + 1], qs[bq]), P(ps[a + 1], qs[bq + 1]), P(ps[a], qs[bq + 1]));
        }
    }
  return b.m;
}

TriMesh sphere_mesh(Vec3 c, double r, int slices, int stacks) {
  Builder b;
  std::vector<uint32_t> idx;
  for (int s = 0; s <= stacks; ++s)
    for (int l = 0; l < slices; ++l) {
      double th = kPi * s / stacks, ph = 2 * kPi * l / slices;
      idx.push_back(b.v({c.x + r * std::sin(th) * std::cos(ph), c.y + r * std::sin(th) * std::sin(ph), c.z + r * std::cos(th)}));
    }
  auto at = [&](int s, int l) { return idx[size_t(s * slices + (l % slices))]; };
  for (int s = 0; s < stacks; ++s)
    for (int l = 0; l < slices; ++l) {
      if (s > 0) b.tri(at(s, l), at(s + 1, l), at(s, l + 1));
      if (s + 1 < stacks) b.tri(at(s, l + 1), at(s + 1, l), at(s + 1, l + 1));
    }
  return b.m;
}

struct Vox {
  std::set<std::tuple<int, int, int>> cells;
  VoxelizeStats st;
};

Vox voxelize(const TriMesh& m, double h, bool fill = true) {
  Vox v;
  VoxelizeOptions o;
  o.leaf = h;
  o.fill = fill;
  v.st = voxelize_mesh(m, o, [&](const Index3& a, uint32_t len) {
    for (uint32_t i = 0; i < len; ++i) v.cells.insert({a.i + int(i), a.j, a.k});
  });
  EXPECT_EQ(v.cells.size(), v.st.occupied);
  return v;
}

double area_of(const TriMesh& m) {
  double a = 0;
  for (const auto& t : m.triangles)
    a += 0.5 * norm(cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]));
  return a;
}

void write_obj(const std::string& path, const TriMesh& m) {
  std::ofstream f(path);
  f.precision(17);
  for (const Vec3& p : m.vertices) f << "v " << p.x << " " << p.y << " " << p.z << "\n";
  for (const auto& t : m.triangles) f << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

}  // namespace

TEST(MeshVoxelize, TriangleBoxOverlapBasics) {
  Vec3 c{0.5, 0.5, 0.5}, e{0.5, 0.5, 0.5};
  EXPECT_TRUE(triangle_box_overlap(c, e, {0.2, 0.2, 0.5}, {0.8, 0.2, 0.5}, {0.5, 0.8, 0.5}));   // inside
  EXPECT_TRUE(triangle_box_overlap(c, e, {-5, -5, 0.5}, {5, -5, 0.5}, {0, 5, 0.5}));          // spans it
  EXPECT_FALSE(triangle_box_overlap(c, e, {2, 2, 2}, {3, 2, 2}, {2, 3, 2}));                 // far
  EXPECT_FALSE(triangle_box_overlap(c, e, {1.2, -1, 0}, {2.5, 0.3, 0}, {1.2, -1, 1}));        // near the edge, outside
  EXPECT_TRUE(triangle_box_overlap(c, e, {0.7, 1.2, 0.5}, {1.2, 0.7, 0.5}, {1.5, 1.5, 0.5}));   // clips a corner
  EXPECT_FALSE(triangle_box_overlap(c, e, {0.9, -1, 0.5}, {2, 0.2, 0.5}, {0.9, -1, 1}));      // passes the corner by
}

// An axis-aligned cube whose faces lie off the grid: every cell the closed
// cube touches, exactly (28^3), and its volume within one voxel layer.
TEST(MeshVoxelize, CubeGivesEveryCellItTouches) {
  const double h = 0.01;
  TriMesh m = box_mesh({0.0123, 0.0123, 0.0123}, {0.2877, 0.2877, 0.2877});
  Vox v = voxelize(m, h);
  EXPECT_EQ(v.st.occupied, 28u * 28 * 28);
  EXPECT_EQ(v.st.shell, 28u * 28 * 28 - 26u * 26 * 26);
  for (const auto& c : v.cells) {
    EXPECT_GE(std::get<0>(c), 1);
    EXPECT_LE(std::get<0>(c), 28);
  }
  double vol = std::pow(0.2754, 3), area = 6 * 0.2754 * 0.2754;
  EXPECT_NEAR(double(v.st.occupied) * h * h * h, vol, area * h);
}

// A tilted cube and a sphere: occupied volume = true volume within one voxel
// layer over the surface (|V_vox - V| <= A h, the stated tolerance).
TEST(MeshVoxelize, TiltedCubeAndSphereVolumes) {
  const double h = 0.005;
  TriMesh cube = box_mesh({-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1});
  double ca = std::cos(0.4), sa = std::sin(0.4), cb = std::cos(0.7), sb = std::sin(0.7);
  for (Vec3& p : cube.vertices) {
    Vec3 q{ca * p.x - sa * p.y, sa * p.x + ca * p.y, p.z};
    p = {q.x + 0.31, cb * q.y - sb * q.z + 0.17, sb * q.y + cb * q.z - 0.05};
  }
  Vox vc = voxelize(cube, h);
  EXPECT_NEAR(double(vc.st.occupied) * h * h * h, 0.008, area_of(cube) * h);
  EXPECT_GT(vc.st.inside, vc.st.shell);

  TriMesh sph = sphere_mesh({0.013, -0.021, 0.007}, 0.1, 96, 48);
  Vox vs = voxelize(sph, h);
  double vol = 4.0 / 3 * kPi * 0.001;
  EXPECT_NEAR(double(vs.st.occupied) * h * h * h, vol, area_of(sph) * h);
  // Centre-inside voxels alone sit below the volume, shell + inside above it.
  EXPECT_LT(double(vs.st.inside) * h * h * h, vol);
  EXPECT_GT(double(vs.st.occupied) * h * h * h, vol * 0.98);
}

// A zero-thickness square sheet: one voxel layer, off the grid or on a grid plane.
TEST(MeshVoxelize, SheetIsOneVoxelLayer) {
  const double h = 0.01;
  for (double z : {0.0537, 0.05, -0.03}) {
    Builder b;
    b.quad({0.0013, 0.0013, z}, {0.2013, 0.0013, z}, {0.2013, 0.2013, z}, {0.0013, 0.2013, z});
    Vox v = voxelize(b.m, h);
    std::set<int> ks;
    for (const auto& c : v.cells) ks.insert(std::get<2>(c));
    ASSERT_EQ(ks.size(), 1u) << "z " << z;
    EXPECT_EQ(*ks.begin(), int(std::floor(z / h))) << "z " << z;
    EXPECT_EQ(v.st.occupied, 21u * 21) << "z " << z;
    EXPECT_EQ(v.st.inside, 0u);
  }
}

// A cube with 3 cm holes punched in two faces still fills solid, and nothing
// leaks out through the holes into the rest of the grid (a second small cube
// stretches the grid beyond the holed one).
TEST(MeshVoxelize, HoledCubeFillsSolidWithoutLeaks) {
  const double h = 0.01;
  TriMesh m = box_mesh({0.0123, 0.0123, 0.0123}, {0.2877, 0.2877, 0.2877}, 0.03);
  TriMesh far = box_mesh({0.5013, 0.5013, 0.5013}, {0.5287, 0.5287, 0.5287});
  uint32_t base = uint32_t(m.vertices.size());
  m.vertices.insert(m.vertices.end(), far.vertices.begin(), far.vertices.end());
  for (auto t : far.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base}), m.material.push_back(0);
  Vox v = voxelize(m, h);
  uint64_t in_big = 0, in_small = 0, elsewhere = 0;
  for (const auto& c : v.cells) {
    int i = std::get<0>(c), j = std::get<1>(c), k = std::get<2>(c);
    bool big = i >= 1 && i <= 28 && j >= 1 && j <= 28 && k >= 1 && k <= 28;
    bool small = i >= 50 && i <= 52 && j >= 50 && j <= 52 && k >= 50 && k <= 52;
    (big ? in_big : small ? in_small : elsewhere)++;
  }
  EXPECT_EQ(in_big, 28u * 28 * 28);  // solid, holes and all
  EXPECT_EQ(in_small, 27u);
  EXPECT_EQ(elsewhere, 0u);         // no leak
}

// An open parabolic dish (a sheet, like Cassini's high-gain antenna): the
// winding number exceeds 0.5 just over its concave side, but the mean over
// that region stays low (it is open over its whole mouth), so it is dropped
// and the dish stays a one-voxel shell.
TEST(MeshVoxelize, OpenDishIsNotFilled) {
  const double h = 0.01;
  for (double depth : {0.05, 0.1, 0.2}) {
    Builder b;
    const double R = 0.4;
    const int rings = 40, seg = 96;
    auto P = [&](int r, int s) {
      double rho = R * r / rings, ph = 2 * kPi * s / seg;
      return Vec3{0.0031 + rho * std::cos(ph), -0.0017 + rho * std::sin(ph), 0.0043 + depth * (rho / R) * (rho / R)};
    };
    for (int r = 0; r < rings; ++r)
      for (int s = 0; s < seg; ++s) {
        uint32_t a = b.v(P(r, s)), c = b.v(P(r + 1, s)), d = b.v(P(r + 1, s + 1)), e = b.v(P(r, s + 1));
        b.tri(a, c, d);
        if (r > 0) b.tri(a, d, e);
      }
    Vox v = voxelize(b.m, h);
    std::printf("dish depth %g: %llu shell, %llu inside, %llu open voxels dropped\n", depth,
                (unsigned long long)v.st.shell, (unsigned long long)v.st.inside, (unsigned long long)v.st.open_voxels);
    EXPECT_LT(double(v.st.inside), 0.02 * double(v.st.shell)) << "depth " << depth;
  }
}

TEST(MeshVoxelize, DegenerateAndNanMeshesAreRefused) {
  Builder b;
  uint32_t a = b.v({0, 0, 0}), c = b.v({1, 1, 1});
  b.tri(a, c, c);
  b.tri(a, a, a);
  VoxelizeOptions o;
  o.leaf = 0.1;
  auto sink = [](const Index3&, uint32_t) {};
  try {
    voxelize_mesh(b.m, o, sink);
    FAIL() << "all-degenerate mesh accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
  b.m.vertices[0].x = NAN;
  EXPECT_THROW(voxelize_mesh(b.m, o, sink), std::runtime_error);
  // A mesh with some degenerate triangles keeps the good ones and counts the rest.
  TriMesh cube = box_mesh({0.0123, 0.0123, 0.0123}, {0.2877, 0.2877, 0.2877});
  cube.triangles.push_back({0, 0, 1});
  cube.material.push_back(0);
  o.leaf = 0.01;
  VoxelizeStats st = voxelize_mesh(cube, o, sink);
  EXPECT_EQ(st.degenerate, 1u);
  EXPECT_EQ(st.occupied, 28u * 28 * 28);
}

TEST(MeshVoxelize, GridThatWouldNotFitIsRefusedWithTheEstimate) {
  TriMesh m = box_mesh({0, 0, 0}, {600, 600, 600});
  VoxelizeOptions o;
  o.leaf = 0.02;
  try {
    voxelize_mesh(m, o, [](const Index3&, uint32_t) {});
    FAIL() << "a 30000^3 grid was accepted";
  } catch (const std::runtime_error& e) {
    std::string w = e.what();
    EXPECT_NE(w.find("30001 x 30001 x 30001"), std::string::npos) << w;
  }
}

// The same box as an OBJ (voxelised by the mesh reader) and as an octree
// written by liboctomap with the same rule (every cell the closed box
// touches): `graspmap plan` gives the same map from both.
TEST(MeshVoxelize, MeshAndOctreeOfTheSameShapeGiveTheSameMap) {
  const double h = 0.01;
  std::string d = test::temp_dir();
  write_obj(d + "/box.obj", box_mesh({0.0123, 0.0123, 0.0123}, {0.2877, 0.1877, 0.0877}));
  octomap::OcTree t(h);
  for (int k = 1; k <= 8; ++k)
    for (int j = 1; j <= 18; ++j)
      for (int i = 1; i <= 28; ++i)
        t.updateNode(octomap::OcTreeKey(uint16_t(i + 32768), uint16_t(j + 32768), uint16_t(k + 32768)), true, true);
  t.updateInnerOccupancy();
  ASSERT_TRUE(t.writeBinary(d + "/box.bt"));
  auto a = test::run_cli({"plan", "--target", d + "/box.obj", "--leaf", "0.01", "--gripper", "simple", "--threads", "2",
                          "--out", d + "/mesh", "--quiet"});
  ASSERT_EQ(a.status, 0) << a.err;
  auto b = test::run_cli({"plan", "--target", d + "/box.bt", "--gripper", "simple", "--threads", "2", "--out",
                          d + "/octree", "--quiet"});
  ASSERT_EQ(b.status, 0) << b.err;
  auto body = [](const std::string& ply) {  // without the lines naming the source file
    std::istringstream in(ply);
    std::string line, out;
    while (std::getline(in, line))
      if (line.find("source") == std::string::npos && line.find("reader") == std::string::npos) out += line + "\n";
    return out;
  };
  std::string pa = test::slurp(d + "/mesh/map.ply"), pb = test::slurp(d + "/octree/map.ply");
  ASSERT_FALSE(pa.empty());
  EXPECT_EQ(body(pa), body(pb));
  // And `voxelize` writes the same voxels as a .bt liboctomap reads.
  auto c = test::run_cli({"voxelize", d + "/box.obj", "--leaf", "0.01", "-o", d + "/vox.bt"});
  ASSERT_EQ(c.status, 0) << c.err;
  octomap::OcTree back(0.1);
  ASSERT_TRUE(back.readBinary(d + "/vox.bt"));
  EXPECT_DOUBLE_EQ(back.getResolution(), h);
  uint64_t n = 0;
  for (auto it = back.begin_leafs(); it != back.end_leafs(); ++it)
    if (back.isNodeOccupied(*it)) n += uint64_t(std::pow(8, 16 - it.getDepth()));
  EXPECT_EQ(n, 28u * 18 * 8);
}

TEST(MeshVoxelize, VoxelsOptionAndUnitsScaleTransform) {
  std::string d = test::temp_dir();
  write_obj(d + "/box.obj", box_mesh({12.3, 12.3, 12.3}, {287.7, 187.7, 87.7}));  // millimetres
  auto r = test::run_cli({"voxelize", d + "/box.obj", "--units", "mm", "--voxels", "50", "-o", d + "/a.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("leaf     0.005508"), std::string::npos) << r.out;  // 275.4 mm / 50
  r = test::run_cli({"voxelize", d + "/box.obj", "--units", "mm", "--scale", "2", "--transform", "1,0,0", "--leaf",
                     "0.01", "-o", d + "/b.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  octomap::OcTree t(0.1);
  ASSERT_TRUE(t.readBinary(d + "/b.bt"));
  double mx, my, mz, Mx, My, Mz;
  t.getMetricMin(mx, my, mz);
  t.getMetricMax(Mx, My, Mz);
  EXPECT_NEAR(mx, 1.02, 1e-9);  // 2 * 0.0123 + 1 -> cell 102
  EXPECT_NEAR(Mx, 1.58, 1e-9);  // 2 * 0.2877 + 1 = 1.5754 -> cell 157, upper face 1.58
}

TEST(MeshVoxelize, BadInputsAreOneLineAndNonZero) {
  std::string d = test::temp_dir();
  auto one_line = [](const test::CliResult& r) {
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  };
  {
    std::ofstream(d + "/empty.obj") << "# nothing\n";
    auto r = test::run_cli({"voxelize", d + "/empty.obj", "--leaf", "0.01", "-o", d + "/o.bt"});
    one_line(r);
  }
  {
    std::ofstream(d + "/degen.obj") << "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n";
    auto r = test::run_cli({"voxelize", d + "/degen.obj", "--leaf", "0.01", "-o", d + "/o.bt"});
    one_line(r);
    EXPECT_NE(r.err.find("degenerate"), std::string::npos) << r.err;
  }
  {
    std::ofstream(d + "/nan.obj") << "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n";
    auto r = test::run_cli({"voxelize", d + "/nan.obj", "--leaf", "0.01", "-o", d + "/o.bt"});
    one_line(r);
    EXPECT_NE(r.err.find("NaN or infinite"), std::string::npos) << r.err;
  }
  {
    // Found by fuzz_mesh_ply (kept here, not as a seed: seeds are valid
    // input): faces past the 2 vertices, whose primitive types assimp's PLY
    // importer got wrong; its triangulation aborted the process.
    std::ofstream(d + "/past.ply") << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\n1 0 0\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    auto r = test::run_cli({"voxelize", d + "/past.ply", "--leaf", "0.01", "-o", d + "/o.bt"});
    one_line(r);
    EXPECT_NE(r.err.find("has a face with vertex index"), std::string::npos) << r.err;
  }
  {
    std::ofstream(d + "/x.xyz") << "1 2 3\n";
    auto r = test::run_cli({"voxelize", d + "/x.xyz", "--leaf", "0.01", "-o", d + "/o.bt"});
    one_line(r);
    EXPECT_NE(r.err.find("no reader for"), std::string::npos) << r.err;
  }
  {
    std::ofstream(d + "/nan.pcd") << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                     "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\nnan 1 2\n";
    auto r = test::run_cli({"voxelize", d + "/nan.pcd", "--leaf", "0.01", "-o", d + "/o.bt"});
    one_line(r);
    EXPECT_NE(r.err.find("no finite point"), std::string::npos) << r.err;
  }
  {
    write_obj(d + "/big.obj", box_mesh({0, 0, 0}, {600, 600, 600}));
    auto r = test::run_cli({"voxelize", d + "/big.obj", "--leaf", "0.02", "-o", d + "/o.bt"});
    one_line(r);
    EXPECT_NE(r.err.find("memory"), std::string::npos) << r.err;
    // Refused with the estimate: the grid and what it would need.
    EXPECT_NE(r.err.find("(30001 x 30001 x 30001 voxels to classify) needs"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("GiB but only"), std::string::npos) << r.err;
  }
  {
    write_obj(d + "/ok.obj", box_mesh({0, 0, 0}, {1, 1, 1}));
    auto r = test::run_cli({"voxelize", d + "/ok.obj", "-o", d + "/o.bt"});  // no leaf
    one_line(r);
    r = test::run_cli({"voxelize", d + "/ok.obj", "--leaf", "1e-5", "-o", d + "/o.bt"});  // beyond the key range
    one_line(r);
  }
}

// plan without --leaf on a mesh: min(W/8, D/2, T/2) of the gripper, printed.
TEST(MeshVoxelize, DefaultLeafRuleIsPrinted) {
  std::string d = test::temp_dir();
  write_obj(d + "/box.obj", box_mesh({0.0123, 0.0123, 0.0123}, {0.2877, 0.1877, 0.0877}));
  auto r = test::run_cli({"info", d + "/box.obj", "--gripper", "robotiq-2f85"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("min(W/8, D/2, T/2) = T/2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("resolution    0.00955"), std::string::npos) << r.out;
}

TEST(BinvoxReader, VoxelsLandInTheirCells) {
  std::string d = test::temp_dir();
  {
    // 2 x 2 x 2 grid, leaf 0.05, translate (0.1, 0, 0): voxels x=1 (all y, z) occupied.
    std::ofstream f(d + "/a.binvox", std::ios::binary);
    f << "#binvox 1\ndim 2 2 2\ntranslate 0.1 0 0\nscale 0.1\ndata\n";
    const unsigned char runs[] = {0, 4, 1, 4};  // index x*4 + z*2 + y
    f.write(reinterpret_cast<const char*>(runs), 4);
  }
  auto r = test::run_cli({"voxelize", d + "/a.binvox", "-o", d + "/a.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  octomap::OcTree t(0.1);
  ASSERT_TRUE(t.readBinary(d + "/a.bt"));
  std::set<std::tuple<int, int, int>> got;
  for (auto it = t.begin_leafs(); it != t.end_leafs(); ++it)
    if (t.isNodeOccupied(*it)) {
      auto k = it.getKey();
      got.insert({int(k[0]) - 32768, int(k[1]) - 32768, int(k[2]) - 32768});
    }
  std::set<std::tuple<int, int, int>> want{{3, 0, 0}, {3, 1, 0}, {3, 0, 1}, {3, 1, 1}};
  EXPECT_EQ(got, want);
  {
    std::ofstream f(d + "/bad.binvox", std::ios::binary);
    f << "#binvox 1\ndim 2 2 2\ndata\n";
  }
  r = test::run_cli({"voxelize", d + "/bad.binvox", "-o", d + "/b.bt"});
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
}

TEST(CloudReader, CellsInDoubleAndOutlierRemoval) {
  // floor(0.3 / 0.1) = 2 in double (a float voxel grid says 3).
  std::vector<Index3> got;
  voxelize_points({{0.3, 0.7, -0.3}}, 0.1, [&](const Index3& a, uint32_t) { got.push_back(a); });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].i, int(std::floor(0.3 / 0.1)));
  EXPECT_EQ(got[0].k, int(std::floor(-0.3 / 0.1)));
  // A dense patch plus a few far points: the outlier filter drops the far ones.
  std::string d = test::temp_dir();
  std::ostringstream pts;
  int n = 0;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j, ++n) pts << 0.005 * i << " " << 0.005 * j << " 0.5\n";
  for (int q = 0; q < 5; ++q, ++n) pts << 3 + q << " " << -2 << " 4\n";
  pts << "nan nan nan\n";
  ++n;
  std::ofstream(d + "/c.pcd") << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH "
                              << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA ascii\n"
                              << pts.str();
  CloudOptions co;
  CloudResult cr = load_clouds({d + "/c.pcd"}, co);
  ASSERT_EQ(cr.views.size(), 1u);
  EXPECT_EQ(cr.views[0].points, uint64_t(n));
  EXPECT_EQ(cr.views[0].finite, uint64_t(n - 1));
  EXPECT_EQ(cr.views[0].dropped_outliers, 5u);
  EXPECT_EQ(cr.points.size(), 1600u);
  co.sor_k = 0;
  co.has_roi = true;
  double roi[6] = {-1, -1, -1, 0.1025, 0.1025, 1};
  std::copy(roi, roi + 6, co.roi);
  cr = load_clouds({d + "/c.pcd"}, co);
  EXPECT_EQ(cr.points.size(), 21u * 21);
}

// ---- real data ---------------------------------------------------------------

// Cassini (not watertight, 26,008 faces) at a coarse leaf: every triangle's
// voxel is kept (thin parts), and every filled voxel is enclosed by shell
// voxels along all six axis directions (no leak into open space).
TEST(RealData, CassiniSolidWithoutLeaksAndThinPartsKept) {
  REQUIRE_SHARED("cassini/Cassini_NASA_model.obj");
  // GRASPMAP_TEST_CASSINI_LEAF runs the same checks at a finer leaf by hand (2 cm: ~1 min).
  const char* env = std::getenv("GRASPMAP_TEST_CASSINI_LEAF");
  const double h = env ? std::atof(env) : 0.1;
  TriMesh m = load_mesh(shared("cassini/Cassini_NASA_model.obj"), GeometryOptions{});
  EXPECT_EQ(m.triangles.size() >= 26008u, true);
  Vox full = voxelize(m, h), shell = voxelize(m, h, false);
  EXPECT_EQ(shell.st.occupied, full.st.shell);
  EXPECT_GT(full.st.inside, 0u);
  for (const auto& t : m.triangles) {
    Vec3 c = (1.0 / 3) * (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]);
    ASSERT_TRUE(full.cells.count({int(std::floor(c.x / h)), int(std::floor(c.y / h)), int(std::floor(c.z / h))}));
  }
  // A filled voxel has the surface on every side; only at a hole in the surface
  // (the votes bridge it) may one direction be open. Nothing is open two ways.
  uint64_t open_one = 0, open_more = 0;
  for (const auto& c : full.cells) {
    if (shell.cells.count(c)) continue;
    int open = 0;
    for (int a = 0; a < 3; ++a)
      for (int s : {-1, 1}) {
        int p[3] = {std::get<0>(c), std::get<1>(c), std::get<2>(c)};
        bool hit = false;
        for (int step = 0; step < 2000 && !hit; ++step) {
          p[a] += s;
          hit = shell.cells.count({p[0], p[1], p[2]}) > 0;
        }
        open += !hit;
      }
    if (open > 0 && std::getenv("GRASPMAP_TEST_CASSINI_LEAF"))
      std::printf("open %d: voxel %d %d %d\n", open, std::get<0>(c), std::get<1>(c), std::get<2>(c));
    open_one += open == 1;
    open_more += open > 1;
  }
  std::printf("Cassini at %g m: %llu occupied, %llu shell, %llu inside; open one way %llu, more %llu\n", h,
              (unsigned long long)full.st.occupied, (unsigned long long)full.st.shell,
              (unsigned long long)full.st.inside, (unsigned long long)open_one, (unsigned long long)open_more);
  EXPECT_EQ(open_more, 0u);
  EXPECT_LT(double(open_one), 0.01 * double(full.st.inside)) << open_one << " of " << full.st.inside;
  // The filled volume stays a small part of the bounding box (about 18 x 13 x 11.7 m).
  EXPECT_LT(double(full.st.occupied), 0.15 * double(full.st.nx * full.st.ny * full.st.nz));
}

TEST(RealData, CassiniPlanEndToEnd) {
  REQUIRE_SHARED("cassini/Cassini_NASA_model.obj");
  std::string d = test::temp_dir();
  // 4 cm: the coarsest leaf the default gripper accepts (h <= W/2); candidates
  // only around the bus and its antenna, to keep the test short.
  auto r = test::run_cli({"plan", "--target", shared("cassini/Cassini_NASA_model.obj"), "--leaf", "0.04", "--rolls",
                          "1", "--roi", "-2", "-2", "-2", "2", "2", "2", "--threads", "2", "--out", d + "/out",
                          "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(test::slurp(d + "/out/grasps.json").empty());
}

// The mug of the PCL stereo scene: a rigid transform levels the table (its
// plane, fitted once by RANSAC, becomes z = 0, z up), then a box keeps what
// stands on the table around the mug; the outlier filter drops stereo noise.
TEST(RealData, MugScanCroppedToTheMug) {
  REQUIRE_SHARED("pcl/table_scene_mug_stereo_textured.pcd");
  const std::string level = "0.9996,0.0235,0.0148,0,0.0,-0.5317,0.847,0,0.0278,-0.8466,-0.5315,0.5154";
  const std::string mug = "roi=0,0.55,0.008,0.17,0.68,0.16";
  std::string d = test::temp_dir();
  auto r = test::run_cli({"voxelize", shared("pcl/table_scene_mug_stereo_textured.pcd"), "--leaf", "0.004",
                          "--transform", level, "--reader-option", mug, "-o", d + "/mug.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  // The figures of docs/readers.md: the box keeps 15,849 points; the outlier
  // filter (k = 30, alpha = 1) drops 1,182 and keeps 14,667; 1,218 voxels.
  EXPECT_NE(r.out.find("307200 points, 209280 finite, 209280 in range, 15849 in roi, 1182 outliers dropped, 14667 kept"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("voxels   1218 occupied"), std::string::npos) << r.out;
  octomap::OcTree t(0.1);
  ASSERT_TRUE(t.readBinary(d + "/mug.bt"));
  double mx, my, mz, Mx, My, Mz;
  t.getMetricMin(mx, my, mz);
  t.getMetricMax(Mx, My, Mz);
  EXPECT_LT(Mz - mz, 0.16);  // a mug, not the table
  EXPECT_LT(My - my, 0.14);
  r = test::run_cli({"plan", "--target", shared("pcl/table_scene_mug_stereo_textured.pcd"), "--leaf", "0.004",
                     "--transform", level, "--reader-option", mug, "--gripper", "yumi", "--rolls", "2", "--threads",
                     "2", "--out", d + "/plan", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
}

TEST(RealData, MilkAndScene) {
  REQUIRE_SHARED("pcl/milk.pcd");
  REQUIRE_SHARED("pcl/milk_cartoon_all_small_clorox.pcd");
  std::string d = test::temp_dir();
  auto r = test::run_cli({"voxelize", shared("pcl/milk.pcd"), "--leaf", "0.005", "-o", d + "/milk.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  r = test::run_cli({"voxelize", shared("pcl/milk_cartoon_all_small_clorox.pcd"), "--leaf", "0.01", "-o", d + "/scene.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  // A binary_compressed PCD with x y z rgba: the figures of docs/readers.md.
  EXPECT_NE(r.out.find("307200 points, 241407 finite, 241407 in range, 241407 in roi, 40088 outliers dropped, 201319 kept"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("voxels   12056 occupied"), std::string::npos) << r.out;
}

TEST(RealData, BunnyViewsMergedAndRegistered) {
  REQUIRE_SHARED("pcl/bun0.pcd");
  REQUIRE_SHARED("pcl/bun4.pcd");
  std::string d = test::temp_dir();
  auto r = test::run_cli({"voxelize", shared("pcl/bun0.pcd"), shared("pcl/bun4.pcd"), "--leaf", "0.003", "-o",
                          d + "/shared_frame.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  r = test::run_cli({"voxelize", shared("pcl/bun0.pcd"), shared("pcl/bun4.pcd"), "--leaf", "0.003", "--register", "-o",
                     d + "/registered.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("icp fitness"), std::string::npos) << r.out;
  r = test::run_cli({"voxelize", shared("pcl/bun0.pcd"), "--leaf", "0.003", "--register", "-o", d + "/x.bt"});
  EXPECT_NE(r.status, 0);
}
