// Reader formats and options (docs/readers.md), beyond the analytic
// meshes of test_mesh_voxelize.cpp: every assimp format the mesh reader takes
// (OBJ, STL ascii and binary, PLY ascii and binary, OFF, glTF, GLB) loads the
// same cube, written here; OBJ material names come back as per-voxel labels;
// units, scale and 3x4/4x4 transforms land where they should; PCD ascii,
// binary, binary_compressed and PLY clouds give the same points; the range
// crop, the box of interest, the thesis's outlier defaults and ICP
// registration of a moved view; merged views count a voxel once; and the
// real bunny views run end to end through `plan`.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <sys/stat.h>

#include "graspmap/io/cloud.hpp"
#include "graspmap/io/mesh.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"
#include "shared_data.hpp"

using graspmap::test::have_shared;
using graspmap::test::shared;
using graspmap::test::shared_root;
#include <nlohmann/json.hpp>

using namespace graspmap;
using namespace graspmap::io;

namespace {

using Cells = std::set<std::tuple<int, int, int>>;


// An axis-aligned box as 8 vertices and 12 outward-facing triangles.
struct CubeMesh {
  std::vector<Vec3> v;
  std::vector<std::array<uint32_t, 3>> f;
};
CubeMesh box(Vec3 lo, Vec3 hi) {
  CubeMesh b;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) b.v.push_back({x ? hi.x : lo.x, y ? hi.y : lo.y, z ? hi.z : lo.z});
  b.f = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
         {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return b;
}

// An OBJ of boxes, box i under `usemtl materials[i]` when given (with a .mtl
// beside it naming them all); no materials: a plain OBJ.
void write_boxes_obj(const std::string& path, const std::vector<CubeMesh>& boxes,
                     const std::vector<std::string>& materials = {}) {
  std::ofstream f(path);
  f.precision(17);
  if (!materials.empty()) {
    const std::string mtl = path.substr(0, path.rfind('.')) + ".mtl";
    std::ofstream m(mtl);
    for (const std::string& n : materials) m << "newmtl " << n << "\nKd 1 1 1\n";
    f << "mtllib " << mtl.substr(mtl.rfind('/') + 1) << "\n";
  }
  for (const CubeMesh& b : boxes)
    for (const Vec3& p : b.v) f << "v " << p.x << " " << p.y << " " << p.z << "\n";
  uint32_t base = 1;
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (!materials.empty()) f << "o box" << i << "\nusemtl " << materials[i] << "\n";
    for (auto t : boxes[i].f) f << "f " << t[0] + base << " " << t[1] + base << " " << t[2] + base << "\n";
    base += uint32_t(boxes[i].v.size());
  }
}

// The cells of a .bt file, by key (spec section 1), and its resolution.
Cells read_bt(const std::string& path, double* res = nullptr) {
  octomap::OcTree t(0.1);
  EXPECT_TRUE(t.readBinary(path)) << path;
  if (res) *res = t.getResolution();
  t.expand();  // pruned inner nodes back into leaves
  Cells c;
  for (auto it = t.begin_leafs(); it != t.end_leafs(); ++it) {
    if (!t.isNodeOccupied(*it)) continue;
    auto k = it.getKey();
    c.insert({int(k[0]) - 32768, int(k[1]) - 32768, int(k[2]) - 32768});
  }
  return c;
}

Cells box_cells(int i0, int j0, int k0, int i1, int j1, int k1) {
  Cells c;
  for (int k = k0; k <= k1; ++k)
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) c.insert({i, j, k});
  return c;
}

template <class T>
void put(std::ostream& o, T x) {
  o.write(reinterpret_cast<const char*>(&x), sizeof x);
}

// The cube [0.0123, 0.0877]^3 (whose closed cells at 1 cm are 1..8) in each format.
void write_cube_formats(const std::string& d, const CubeMesh& b) {
  {
    std::ofstream f(d + "/cube.obj");
    f.precision(17);
    for (const Vec3& p : b.v) f << "v " << p.x << " " << p.y << " " << p.z << "\n";
    for (auto t : b.f) f << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
  {
    std::ofstream f(d + "/cube_ascii.stl");
    f.precision(9);
    f << "solid cube\n";
    for (auto t : b.f) {
      f << " facet normal 0 0 0\n  outer loop\n";
      for (uint32_t i : t) f << "   vertex " << b.v[i].x << " " << b.v[i].y << " " << b.v[i].z << "\n";
      f << "  endloop\n endfacet\n";
    }
    f << "endsolid cube\n";
  }
  {
    std::ofstream f(d + "/cube_binary.stl", std::ios::binary);
    char header[80] = "graspmap test cube (binary STL)";
    f.write(header, 80);
    put<uint32_t>(f, uint32_t(b.f.size()));
    for (auto t : b.f) {
      for (int q = 0; q < 3; ++q) put<float>(f, 0.f);
      for (uint32_t i : t) put<float>(f, float(b.v[i].x)), put<float>(f, float(b.v[i].y)), put<float>(f, float(b.v[i].z));
      put<uint16_t>(f, 0);
    }
  }
  auto ply_header = [&](std::ostream& f, const char* format) {
    f << "ply\nformat " << format << " 1.0\nelement vertex " << b.v.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << b.f.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  };
  {
    std::ofstream f(d + "/cube_ascii.ply");
    f.precision(9);
    ply_header(f, "ascii");
    for (const Vec3& p : b.v) f << p.x << " " << p.y << " " << p.z << "\n";
    for (auto t : b.f) f << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  }
  {
    std::ofstream f(d + "/cube_binary.ply", std::ios::binary);
    ply_header(f, "binary_little_endian");
    for (const Vec3& p : b.v) put<float>(f, float(p.x)), put<float>(f, float(p.y)), put<float>(f, float(p.z));
    for (auto t : b.f) {
      put<uint8_t>(f, 3);
      for (uint32_t i : t) put<int32_t>(f, int32_t(i));
    }
  }
  {
    std::ofstream f(d + "/cube.off");
    f.precision(17);
    f << "OFF\n" << b.v.size() << " " << b.f.size() << " 0\n";
    for (const Vec3& p : b.v) f << p.x << " " << p.y << " " << p.z << "\n";
    for (auto t : b.f) f << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  }
  // glTF 2.0: float positions and uint16 indices in one buffer.
  std::string buf;
  {
    std::ostringstream o;
    for (const Vec3& p : b.v) put<float>(o, float(p.x)), put<float>(o, float(p.y)), put<float>(o, float(p.z));
    for (auto t : b.f)
      for (uint32_t i : t) put<uint16_t>(o, uint16_t(i));
    buf = o.str();
  }
  const size_t pos_bytes = b.v.size() * 12, idx_bytes = b.f.size() * 6;
  auto json = [&](const std::string& buffer) {
    std::ostringstream j;
    j << "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
      << "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
      << "\"buffers\":[{\"byteLength\":" << buf.size() << buffer << "}],"
      << "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":" << pos_bytes
      << "},{\"buffer\":0,\"byteOffset\":" << pos_bytes << ",\"byteLength\":" << idx_bytes << "}],"
      << "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" << b.v.size()
      << ",\"type\":\"VEC3\",\"min\":[0.0123,0.0123,0.0123],\"max\":[0.0877,0.0877,0.0877]},"
      << "{\"bufferView\":1,\"componentType\":5123,\"count\":" << 3 * b.f.size() << ",\"type\":\"SCALAR\"}]}";
    return j.str();
  };
  {
    static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string enc;
    for (size_t i = 0; i < buf.size(); i += 3) {
      uint32_t n = uint32_t(uint8_t(buf[i])) << 16;
      if (i + 1 < buf.size()) n |= uint32_t(uint8_t(buf[i + 1])) << 8;
      if (i + 2 < buf.size()) n |= uint32_t(uint8_t(buf[i + 2]));
      enc += b64[(n >> 18) & 63], enc += b64[(n >> 12) & 63];
      enc += i + 1 < buf.size() ? b64[(n >> 6) & 63] : '=';
      enc += i + 2 < buf.size() ? b64[n & 63] : '=';
    }
    std::ofstream(d + "/cube.gltf") << json(",\"uri\":\"data:application/octet-stream;base64," + enc + "\"");
  }
  {
    std::string j = json("");
    while (j.size() % 4) j += ' ';
    std::string bin = buf;
    while (bin.size() % 4) bin += '\0';
    std::ofstream f(d + "/cube.glb", std::ios::binary);
    put<uint32_t>(f, 0x46546C67u), put<uint32_t>(f, 2), put<uint32_t>(f, uint32_t(12 + 8 + j.size() + 8 + bin.size()));
    put<uint32_t>(f, uint32_t(j.size())), put<uint32_t>(f, 0x4E4F534Au);
    f.write(j.data(), std::streamsize(j.size()));
    put<uint32_t>(f, uint32_t(bin.size())), put<uint32_t>(f, 0x004E4942u);
    f.write(bin.data(), std::streamsize(bin.size()));
  }
}

}  // namespace

// Every format of the mesh reader, written here, loads through assimp as the
// same closed cube and voxelises (through `graspmap voxelize`, as a user runs
// it) to exactly the 8^3 cells it touches. A file assimp cannot read, and a
// PLY of points only, are refused in one line.
TEST(MeshFormats, EveryAssimpFormatGivesTheSameCube) {
  std::string d = test::temp_dir();
  write_cube_formats(d, box({0.0123, 0.0123, 0.0123}, {0.0877, 0.0877, 0.0877}));
  const Cells want = box_cells(1, 1, 1, 8, 8, 8);
  const std::map<std::string, std::string> formats = {
      {"cube.obj", "Wavefront"},      {"cube_ascii.stl", "STL"}, {"cube_binary.stl", "STL"},
      {"cube_ascii.ply", "PLY"},      {"cube_binary.ply", "PLY"}, {"cube.off", "OFF"},
      {"cube.gltf", "glTF2"},         {"cube.glb", "glTF2"}};
  for (const auto& [file, importer] : formats) {
    SCOPED_TRACE(file);
    TriMesh m = load_mesh(d + "/" + file, GeometryOptions{});
    EXPECT_EQ(m.triangles.size(), 12u);
    EXPECT_NE(m.format.find(importer), std::string::npos) << m.format;
    auto r = test::run_cli({"voxelize", d + "/" + file, "--leaf", "0.01", "-o", d + "/" + file + ".bt"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("(reader mesh)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("voxels   512 occupied, 296 shell"), std::string::npos) << r.out;
    double res = 0;
    EXPECT_EQ(read_bt(d + "/" + file + ".bt", &res), want);
    EXPECT_DOUBLE_EQ(res, 0.01);
  }
  {
    std::ofstream(d + "/broken.stl") << "solid x\n facet normal 0 0 0\n  outer loop\n   vertex 0 0\n";
    auto r = test::run_cli({"voxelize", d + "/broken.stl", "--leaf", "0.01", "-o", d + "/o.bt"});
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  }
  {
    std::ofstream(d + "/points.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                        "property float z\nend_header\n0 0 0\n0.1 0 0\n0 0.1 0\n";
    auto r = test::run_cli({"voxelize", d + "/points.ply", "--leaf", "0.01", "-o", d + "/o.bt"});
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("it is a point cloud; read it with --reader cloud"), std::string::npos) << r.err;
    r = test::run_cli({"voxelize", d + "/points.ply", "--reader", "cloud", "--reader-option", "sor_k=0", "--leaf",
                       "0.01", "-o", d + "/p.bt"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(read_bt(d + "/p.bt"), (Cells{{0, 0, 0}, {10, 0, 0}, {0, 10, 0}}));
  }
}

// Empty and non-finite meshes, in several formats: one line naming what is
// wrong (not assimp's internal wording), and a non-zero exit.
TEST(MeshFormats, EmptyAndNonFiniteMeshesAreNamed) {
  std::string d = test::temp_dir();
  std::ofstream(d + "/zero.obj").flush();
  std::ofstream(d + "/short.obj") << "# none\n";
  std::ofstream(d + "/comments.obj") << "# a comment line longer than sixteen bytes\n# and another\n";
  std::ofstream(d + "/vertices.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  std::ofstream(d + "/solid.stl") << "solid x\nendsolid x\n";
  std::ofstream(d + "/empty.ply") << "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                                     "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
  std::ofstream(d + "/nan.obj") << "v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n";
  std::ofstream(d + "/inf.obj") << "v 0 0 0\nv 1 0 -inf\nv 0 1 0\nf 1 2 3\n";
  {
    std::ofstream f(d + "/nan.stl", std::ios::binary);
    char header[80] = "binary STL with a NaN vertex";
    f.write(header, 80);
    put<uint32_t>(f, 1);
    const float v[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, NAN, 1, 0};
    for (float x : v) put<float>(f, x);
    put<uint16_t>(f, 0);
  }
  const std::map<std::string, std::string> want = {
      {"zero.obj", "is empty (0 bytes)"},
      {"short.obj", "is empty: no vertices, no triangles"},
      {"comments.obj", "is empty"},
      {"vertices.obj", "has no faces, only 3 vertices"},
      {"solid.stl", "is empty"},
      {"empty.ply", "is empty: no vertices, no triangles"},
      {"nan.obj", "has 1 vertex that is NaN or infinite"},
      {"inf.obj", "NaN or infinite"},
      {"nan.stl", "NaN or infinite"},
      {"missing.obj", "no such file"}};
  for (const auto& [file, message] : want) {
    auto r = test::run_cli({"voxelize", d + "/" + file, "--leaf", "0.01", "-o", d + "/o.bt"});
    EXPECT_EQ(r.status, 1) << file;
    EXPECT_EQ(test::count_lines(r.err), 1u) << file << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << file << ": " << r.err;
  }
}

// OBJ `usemtl` names travel with the voxels they came from: two boxes with
// two materials give a labels CSV with one row per shell voxel, each voxel
// labelled with its own box's material; the names are in the info too.
TEST(MeshFormats, ObjMaterialNamesBecomePerVoxelLabels) {
  std::string d = test::temp_dir();
  write_boxes_obj(d + "/two.obj",
                  {box({0.0123, 0.0123, 0.0123}, {0.0877, 0.0877, 0.0877}),
                   box({0.2123, 0.0123, 0.0123}, {0.2877, 0.0877, 0.0877})},
                  {"red_paint", "blue_foil"});
  auto r = test::run_cli({"voxelize", d + "/two.obj", "--leaf", "0.01", "--reader-option", "labels=" + d + "/labels.csv",
                          "-o", d + "/two.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("red_paint,blue_foil"), std::string::npos) << r.out;
  std::istringstream in(test::slurp(d + "/labels.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "i,j,k,material");
  std::map<std::string, Cells> by_label;
  while (std::getline(in, line)) {
    int i, j, k;
    char name[64] = {0};
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%d,%63s", &i, &j, &k, name), 4) << line;
    by_label[name].insert({i, j, k});
  }
  ASSERT_EQ(by_label.size(), 2u);
  // The shell of each 8^3 box (8^3 - 6^3 voxels), each with its own material.
  Cells shell_a = box_cells(1, 1, 1, 8, 8, 8), shell_b = box_cells(21, 1, 1, 28, 8, 8);
  for (const auto& c : box_cells(2, 2, 2, 7, 7, 7)) shell_a.erase(c);
  for (const auto& c : box_cells(22, 2, 2, 27, 7, 7)) shell_b.erase(c);
  EXPECT_EQ(by_label["red_paint"], shell_a);
  EXPECT_EQ(by_label["blue_foil"], shell_b);
  // Straight from the voxeliser: a label for every shell voxel, none for inside ones.
  TriMesh m = load_mesh(d + "/two.obj", GeometryOptions{});
  VoxelizeOptions vo;
  vo.leaf = 0.01;
  vo.want_labels = true;
  std::vector<VoxelLabel> labels;
  VoxelizeStats st = voxelize_mesh(m, vo, [](const Index3&, uint32_t) {}, &labels);
  EXPECT_EQ(labels.size(), st.shell);
  EXPECT_EQ(st.occupied, 2u * 512);
}

// The labels travel with the voxels through the reader ABI into the map:
// map.ply's `material` property names each surface voxel's material (its
// header lists the names), and grasps.json names the material of each grasp.
TEST(MeshFormats, ObjMaterialsReachTheMapAndTheGrasps) {
  std::string d = test::temp_dir();
  // Two 4 cm wide bars 20 cm apart: narrow enough for the jaws to close on.
  write_boxes_obj(d + "/two.obj",
                  {box({0.0023, 0.0023, 0.0023}, {0.0377, 0.0377, 0.1977}),
                   box({0.2023, 0.0023, 0.0023}, {0.2377, 0.0377, 0.1977})},
                  {"red_paint", "blue_foil"});
  auto r = test::run_cli({"plan", "--target", d + "/two.obj", "--leaf", "0.005", "--metric", "1", "--top", "20",
                          "--formats", "ply,json", "--out", d + "/out", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  test::Ply ply = test::read_ply(d + "/out/map.ply");
  ASSERT_TRUE(ply.columns.count("material")) << "no material property";
  std::map<std::string, int> id;
  for (const std::string& c : ply.comments) {
    const std::string pre = "graspmap material_";
    if (c.rfind(pre, 0) != 0) continue;
    size_t eq = c.find('=');
    id[c.substr(eq + 1)] = std::stoi(c.substr(pre.size(), eq - pre.size()));
  }
  ASSERT_EQ(id.size(), 2u);
  ASSERT_TRUE(id.count("red_paint") && id.count("blue_foil"));
  size_t seen[2] = {0, 0};
  for (size_t v = 0; v < ply.count; ++v) {
    // Every surface voxel of these solid bars is a shell voxel: each one has
    // the material of the bar it lies in (bar a: x < 0.1 m).
    const double x = ply.columns["x"][v];
    const int m = int(ply.columns["material"][v]);
    ASSERT_EQ(m, x < 0.1 ? id["red_paint"] : id["blue_foil"]) << "voxel " << v << " at x " << x;
    ++seen[x < 0.1 ? 0 : 1];
  }
  EXPECT_GT(seen[0], 100u);
  EXPECT_GT(seen[1], 100u);
  auto doc = nlohmann::json::parse(test::slurp(d + "/out/grasps.json"));
  ASSERT_FALSE(doc["grasps"].empty());
  for (const auto& g : doc["grasps"])
    EXPECT_EQ(g["material"], g["position"][0].get<double>() < 0.1 ? "red_paint" : "blue_foil") << g.dump();
  // A mesh without named materials writes neither the property nor the field.
  write_boxes_obj(d + "/plain.obj", {box({0.0023, 0.0023, 0.0023}, {0.0377, 0.0377, 0.1977})});
  auto p = test::run_cli({"plan", "--target", d + "/plain.obj", "--leaf", "0.005", "--metric", "1", "--formats",
                          "ply,json", "--out", d + "/plain", "--quiet"});
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_FALSE(test::read_ply(d + "/plain/map.ply").columns.count("material"));
  EXPECT_EQ(test::slurp(d + "/plain/grasps.json").find("material"), std::string::npos);
}

// Units, scale, then the transform (3, 12 or 16 numbers): p -> T (units * scale * p).
TEST(MeshFormats, UnitsScaleAndMatrixTransforms) {
  std::string d = test::temp_dir();
  {
    std::ofstream f(d + "/cm.obj");  // the box [1.23, 8.77] cm
    CubeMesh b = box({1.23, 1.23, 1.23}, {8.77, 8.77, 3.77});
    f.precision(17);
    for (const Vec3& p : b.v) f << "v " << p.x << " " << p.y << " " << p.z << "\n";
    for (auto t : b.f) f << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
  auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> a{"voxelize", d + "/cm.obj", "--leaf", "0.01", "-o", d + "/o.bt"};
    a.insert(a.end(), extra.begin(), extra.end());
    auto r = test::run_cli(a);
    EXPECT_EQ(r.status, 0) << r.err;
    return read_bt(d + "/o.bt");
  };
  EXPECT_EQ(run({"--units", "cm"}), box_cells(1, 1, 1, 8, 8, 3));
  EXPECT_EQ(run({"--units", "mm", "--scale", "10"}), box_cells(1, 1, 1, 8, 8, 3));
  // A quarter turn about z, then 0.5 m along x, as a 3x4 and as a 4x4 matrix:
  // (x, y, z) -> (0.5 - y, x, z): x in [0.4123, 0.4877] -> cells 41..48.
  const Cells turned = box_cells(41, 1, 1, 48, 8, 3);
  EXPECT_EQ(run({"--units", "cm", "--transform", "0,-1,0,0.5,1,0,0,0,0,0,1,0"}), turned);
  EXPECT_EQ(run({"--units", "cm", "--transform", "0 -1 0 0.5 1 0 0 0 0 0 1 0 0 0 0 1"}), turned);
  // The transform comes after the scale: a translation is not scaled.
  EXPECT_EQ(run({"--units", "cm", "--scale", "2", "--transform", "0.1,0,0"}), box_cells(12, 2, 2, 27, 17, 7));
  // Inches: 1.23 in = 3.1242 cm.
  EXPECT_EQ(run({"--units", "in"}), box_cells(3, 3, 3, 22, 22, 9));
  for (std::vector<std::string> bad : {std::vector<std::string>{"--units", "parsec"}, {"--transform", "1,2"},
                                       {"--transform", "0,0,0,0,0,0,0,0,0,0,0,0"}, {"--scale", "-1"},
                                       {"--transform", "1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1"}}) {
    std::vector<std::string> a{"voxelize", d + "/cm.obj", "--leaf", "0.01", "-o", d + "/o.bt"};
    a.insert(a.end(), bad.begin(), bad.end());
    auto r = test::run_cli(a);
    EXPECT_NE(r.status, 0) << bad[1];
    EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  }
}

namespace {

// Points of a 40 x 40 patch on z = 0.5 plus 5 far outliers and one NaN point.
std::vector<std::array<float, 3>> patch_points() {
  std::vector<std::array<float, 3>> p;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) p.push_back({0.005f * i + 0.0012f, 0.005f * j + 0.0012f, 0.5f});
  for (int q = 0; q < 5; ++q) p.push_back({3.f + q, -2.f, 4.f});
  p.push_back({NAN, NAN, NAN});
  return p;
}

std::string pcd_header(size_t n, const char* data) {
  std::ostringstream h;
  h << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << n
    << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA " << data << "\n";
  return h.str();
}

void write_cloud_formats(const std::string& d, const std::vector<std::array<float, 3>>& pts) {
  const size_t n = pts.size();
  {
    std::ofstream f(d + "/c_ascii.pcd");
    f.precision(9);
    f << pcd_header(n, "ascii");
    for (auto& p : pts) f << p[0] << " " << p[1] << " " << p[2] << "\n";
  }
  {
    std::ofstream f(d + "/c_binary.pcd", std::ios::binary);
    f << pcd_header(n, "binary");
    for (auto& p : pts) put(f, p[0]), put(f, p[1]), put(f, p[2]);
  }
  {
    // binary_compressed: the fields one after another (all x, all y, all z),
    // LZF-compressed; literal runs of up to 32 bytes are a valid LZF stream.
    std::string raw;
    for (int a = 0; a < 3; ++a)
      for (auto& p : pts) raw.append(reinterpret_cast<const char*>(&p[size_t(a)]), 4);
    std::string lzf;
    for (size_t s = 0; s < raw.size(); s += 32) {
      size_t len = std::min<size_t>(32, raw.size() - s);
      lzf += char(len - 1);
      lzf.append(raw, s, len);
    }
    std::ofstream f(d + "/c_compressed.pcd", std::ios::binary);
    f << pcd_header(n, "binary_compressed");
    put<uint32_t>(f, uint32_t(lzf.size())), put<uint32_t>(f, uint32_t(raw.size()));
    f.write(lzf.data(), std::streamsize(lzf.size()));
  }
  auto ply_header = [&](std::ostream& f, const char* format) {
    f << "ply\nformat " << format << " 1.0\nelement vertex " << n
      << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  };
  {
    std::ofstream f(d + "/c_ascii.ply");
    f.precision(9);
    ply_header(f, "ascii");
    for (auto& p : pts) f << p[0] << " " << p[1] << " " << p[2] << "\n";
  }
  {
    std::ofstream f(d + "/c_binary.ply", std::ios::binary);
    ply_header(f, "binary_little_endian");
    for (auto& p : pts) put(f, p[0]), put(f, p[1]), put(f, p[2]);
  }
}

}  // namespace

// The same points as PCD ascii, binary and binary_compressed and as PLY ascii
// and binary: the same counts at every step (NaN dropped, the 5 far points
// dropped by the k = 30, alpha = 1 outlier filter, the thesis's defaults) and
// the same voxels through `graspmap voxelize`.
TEST(CloudFormats, PcdAsciiBinaryCompressedAndPlyGiveTheSameVoxels) {
  CloudOptions defaults;
  EXPECT_EQ(defaults.sor_k, 30);
  EXPECT_EQ(defaults.sor_alpha, 1.0);
  std::string d = test::temp_dir();
  auto pts = patch_points();
  write_cloud_formats(d, pts);
  const Cells want = box_cells(0, 0, 50, 19, 19, 50);  // 0.0012 .. 0.1962 at 1 cm, z 0.5 -> cell 50
  for (const char* file : {"c_ascii.pcd", "c_binary.pcd", "c_compressed.pcd", "c_ascii.ply", "c_binary.ply"}) {
    SCOPED_TRACE(file);
    CloudResult cr = load_clouds({d + "/" + file}, CloudOptions{});
    ASSERT_EQ(cr.views.size(), 1u);
    EXPECT_EQ(cr.views[0].points, pts.size());
    EXPECT_EQ(cr.views[0].finite, pts.size() - 1);
    EXPECT_EQ(cr.views[0].dropped_outliers, 5u);
    EXPECT_EQ(cr.views[0].kept, 1600u);
    std::vector<std::string> a{"voxelize", d + "/" + file, "--leaf", "0.01", "-o", d + "/o.bt"};
    if (std::string(file).find(".ply") != std::string::npos) a.insert(a.end(), {"--reader", "cloud"});
    auto r = test::run_cli(a);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("(reader cloud)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1606 points, 1605 finite, 1605 in range, 1605 in roi, 5 outliers dropped, 1600 kept"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("statistical outlier removal k=30 alpha=1"), std::string::npos) << r.out;
    EXPECT_EQ(read_bt(d + "/o.bt"), want);
  }
  // sor_k=0 keeps the far points; sor_alpha and sor_k are options.
  auto r = test::run_cli({"voxelize", d + "/c_binary.pcd", "--leaf", "0.01", "--reader-option", "sor_k=0", "-o", d + "/o.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_bt(d + "/o.bt").size(), want.size() + 5);
  r = test::run_cli({"voxelize", d + "/c_binary.pcd", "--leaf", "0.01", "--reader-option", "sor_k=many", "-o", d + "/o.bt"});
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
}

// range=MIN,MAX is the distance from the sensor origin before the transform;
// roi= is the box after it; a cloud that no point survives is refused.
TEST(CloudFormats, RangeCropAndBoxOfInterest) {
  std::string d = test::temp_dir();
  std::ostringstream body;
  const double dist[] = {0.5, 1.0, 1.5, 2.0, 3.0};
  for (double r : dist) body << r << " 0 0\n";  // on the x axis: distance r
  std::ofstream(d + "/line.pcd") << pcd_header(5, "ascii") << body.str();
  CloudOptions co;
  co.sor_k = 0;
  co.range_min = 0.9, co.range_max = 2.1;
  co.geo.has_transform = true;
  co.geo.transform = {1, 0, 0, 10, 0, 1, 0, 0, 0, 0, 1, 0};  // moved 10 m: the range still applies before
  CloudResult cr = load_clouds({d + "/line.pcd"}, co);
  EXPECT_EQ(cr.views[0].in_range, 3u);
  ASSERT_EQ(cr.points.size(), 3u);
  EXPECT_DOUBLE_EQ(cr.points[0].x, 11.0);
  co.has_roi = true;
  double roi[6] = {11.2, -1, -1, 12.5, 1, 1};  // after the transform: keeps 11.5 and 12
  std::copy(roi, roi + 6, co.roi);
  cr = load_clouds({d + "/line.pcd"}, co);
  EXPECT_EQ(cr.views[0].in_roi, 2u);
  EXPECT_EQ(cr.points.size(), 2u);
  // Through the CLI: --units cm makes the distances 5 mm .. 3 cm before the
  // range; 1, 1.5 and 2 cm fall in the cells 2, 4 and 5 of 3.5 mm.
  auto r = test::run_cli({"voxelize", d + "/line.pcd", "--units", "cm", "--leaf", "0.0035", "--reader-option",
                          "range=0.009,0.021", "--reader-option", "sor_k=0", "-o", d + "/o.bt"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_bt(d + "/o.bt"), (Cells{{2, 0, 0}, {4, 0, 0}, {5, 0, 0}}));
  r = test::run_cli({"voxelize", d + "/line.pcd", "--leaf", "0.01", "--reader-option", "roi=5,5,5,6,6,6", "-o", d + "/o.bt"});
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("no point left"), std::string::npos) << r.err;
}

// Two views of one bumpy surface, sampled at different points (as two scans
// are), the second moved by a small rigid motion: without --register they are
// taken to share a frame (two offset copies), with it ICP brings the second
// back onto the first.
TEST(CloudFormats, MergedViewsAndIcpRegistration) {
  std::string d = test::temp_dir();
  auto surface = [](double x, double y) {
    auto bump = [&](double cx, double cy, double h, double w) {
      return h * std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (w * w));
    };
    return bump(0.05, 0.02, 0.03, 0.03) + bump(-0.06, 0.07, 0.025, 0.025) + bump(-0.03, -0.08, -0.02, 0.035) +
           bump(0.09, -0.07, 0.02, 0.02);
  };
  // View 1 on a 2.5 mm grid; view 2 on a jittered 5 mm grid (q), then moved.
  std::vector<Vec3> a, q;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {
      double x = -0.12375 + 0.0025 * i, y = -0.12375 + 0.0025 * j;
      a.push_back({x, y, surface(x, y)});
    }
  uint32_t seed = 12345;
  auto jitter = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (double(seed >> 8) / double(1u << 24) - 0.5) * 0.004;
  };
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      double x = -0.0975 + 0.005 * i + jitter(), y = -0.0975 + 0.005 * j + jitter();
      q.push_back({x, y, surface(x, y)});
    }
  const double th = 0.03, c = std::cos(th), s = std::sin(th);
  const Vec3 t{0.006, -0.004, 0.003};
  std::vector<Vec3> b;
  for (const Vec3& p : q) b.push_back({c * p.x - s * p.y + t.x, s * p.x + c * p.y + t.y, p.z + t.z});
  auto write = [&](const std::string& path, const std::vector<Vec3>& pts) {
    std::ofstream f(path);
    f.precision(9);
    f << pcd_header(pts.size(), "ascii");
    for (const Vec3& p : pts) f << p.x << " " << p.y << " " << p.z << "\n";
  };
  write(d + "/a.pcd", a);
  write(d + "/b.pcd", b);
  CloudOptions co;
  co.sor_k = 0;
  co.geo.leaf = 0.005;
  CloudResult shared_frame = load_clouds({d + "/a.pcd", d + "/b.pcd"}, co);
  co.register_icp = true;
  CloudResult reg = load_clouds({d + "/a.pcd", d + "/b.pcd"}, co);
  ASSERT_EQ(reg.points.size(), a.size() + q.size());
  EXPECT_TRUE(reg.views[1].registered);
  EXPECT_TRUE(reg.views[1].icp_converged);
  double worst_before = 0, worst_after = 0, mean_after = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    worst_before = std::max(worst_before, norm(shared_frame.points[a.size() + i] - q[i]));
    double e = norm(reg.points[a.size() + i] - q[i]);
    worst_after = std::max(worst_after, e);
    mean_after += e / double(q.size());
  }
  std::printf("view 2 from its true place: %.2f mm at worst before ICP; after, %.3f mm mean, %.3f mm worst\n",
              1e3 * worst_before, 1e3 * mean_after, 1e3 * worst_after);
  EXPECT_GT(worst_before, 0.007);
  EXPECT_LT(worst_after, 0.001) << "ICP left view 2 " << worst_after << " m from its place";
  // Through the CLI: the same file twice is one set of voxels (counted once);
  // the moved view without --register lies off the first one (voxels of its
  // own), with it on the first one.
  auto single = test::run_cli({"voxelize", d + "/a.pcd", "--leaf", "0.005", "--reader-option", "sor_k=0", "-o", d + "/1.bt"});
  ASSERT_EQ(single.status, 0) << single.err;
  auto twice = test::run_cli({"voxelize", d + "/a.pcd", d + "/a.pcd", "--leaf", "0.005", "--reader-option", "sor_k=0",
                              "-o", d + "/2.bt"});
  ASSERT_EQ(twice.status, 0) << twice.err;
  const size_t n1 = read_bt(d + "/1.bt").size();
  EXPECT_EQ(read_bt(d + "/2.bt").size(), n1);
  EXPECT_NE(twice.out.find("voxels   " + std::to_string(n1) + " occupied"), std::string::npos) << twice.out;
  auto merged = test::run_cli({"voxelize", d + "/a.pcd", d + "/b.pcd", "--leaf", "0.005", "--reader-option", "sor_k=0",
                               "-o", d + "/m.bt"});
  ASSERT_EQ(merged.status, 0) << merged.err;
  auto registered = test::run_cli({"voxelize", d + "/a.pcd", d + "/b.pcd", "--leaf", "0.005", "--register",
                                   "--reader-option", "sor_k=0", "-o", d + "/r.bt"});
  ASSERT_EQ(registered.status, 0) << registered.err;
  EXPECT_NE(registered.out.find("icp fitness"), std::string::npos) << registered.out;
  const size_t nm = read_bt(d + "/m.bt").size(), nr = read_bt(d + "/r.bt").size();
  std::printf("voxels: view 1 alone %zu, merged in a shared frame %zu, registered %zu\n", n1, nm, nr);
  EXPECT_GT(double(nm), double(n1) + 0.3 * double(q.size())) << nm << " vs " << n1;
  EXPECT_LT(double(nr), double(n1) + 0.05 * double(q.size())) << nr << " vs " << n1;
}

// ---- real data ---------------------------------------------------------------

// The bunny's two views, aligned by ICP, as the target of a plan.
TEST(RealData, BunnyMergedPlanEndToEnd) {
  REQUIRE_SHARED("pcl/bun0.pcd");
  REQUIRE_SHARED("pcl/bun4.pcd");
  std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", shared("pcl/bun0.pcd"), "--target", shared("pcl/bun4.pcd"), "--register",
                          "--leaf", "0.003", "--gripper", "yumi", "--rolls", "2", "--threads", "2", "--out", d + "/out"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("bun0.pcd;"), std::string::npos) << r.out;
  EXPECT_FALSE(test::slurp(d + "/out/grasps.json").empty());
  EXPECT_FALSE(test::slurp(d + "/out/map.ply").empty());
}

// Inputs the fuzzers found (tests/fuzz): each is refused with one line, at
// once, before assimp or PCL can hang, allocate without bound, or read past
// their buffers.
TEST(FuzzFindings, MalformedFilesAreRefusedBeforeTheLibrariesSeeThem) {
  std::string d = test::temp_dir();
  struct Case {
    const char* name;
    std::string bytes;
    std::vector<std::string> extra;
    const char* needle;
  };
  const std::vector<Case> cases = {
      // assimp's PLY reader spun for more than 10 s on a broken header line.
      {"hang.ply",
       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element e3a(e 4\np 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
       {},
       "malformed PLY header: line 8 'p 2 1' (not a PLY header keyword)"},
      // ... and allocated for a count the file cannot hold.
      {"huge.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
       {},
       "its elements need at least 48000000001 bytes but the file has"},
      // PCL's conversion indexed an empty cloud (a PCD without WIDTH, a PLY of 0 vertices with data).
      {"nowidth.pcd",
       std::string("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTO 3\nHEIGHT 1\n"
                   "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary\n") +
           std::string(36, '\0'),
       {"--reader", "cloud"},
       "'WIDTO 3' (not a PCD header keyword)"},
      // PCL's PCDReader crashed (SEGV) on a misspelt FIELDS line.
      {"fields.pcd",
       std::string("VERSION 0.7\nFIELMS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                   "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary\n") +
           std::string(36, '\0'),
       {"--reader", "cloud"},
       "'FIELMS x y z' (not a PCD header keyword)"},
      // assimp took a first line that only starts with "ply" for PLY and spun.
      {"prefix.ply", "plyproperty floaply\nformat ascii 1.0\nelement vertex 4\nprt opertz", {},
       "malformed PLY header: the first line is not 'ply'"},
      // assimp aborted the process on a face line with bytes that are no number.
      {"abort.ply",
       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
       "3 0 2 1\n3 0 1 3\n3 0 3 2\n\xcb\xdf\xce\xdf" "2 3\n",
       {},
       "its ascii PLY body holds a byte that is no number"},
      // assimp's triangulation asserted (aborting the process) on faces of
      // no indices, lists of length 0; the check lets them by, the reader
      // drops them.
      {"emptyfaces.ply",
       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0\n0\n",
       {},
       "has no faces, only 4 vertices"},
      // ... and on a body shorter than its header.
      {"shortbody.ply",
       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 2 3\n",
       {},
       "its ascii PLY body ends before element 'vertex' instance 2 of 4"},
      // assimp asked for gigabytes for a list's length past its count type ...
      {"longlist.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n544444444 0 1 2\n",
       {},
       "body line 4 (element 'face' instance 1 of 1) gives a list the length '544444444'"},
      // ... or past the numbers on its line,
      {"longlist32.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n544444444 0 1 2\n",
       {},
       "gives a list the length 544444444 but holds 3 numbers after it"},
      // ... or, in a binary body, past its end.
      {"longlist.bin.ply",
       std::string("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n") +
           std::string(36, '\0') + std::string("\x1c\x6a\x73\x20", 4) + std::string(12, '\0'),
       {},
       "its binary PLY body gives element 'face' instance 1 of 1 a list of 544434716 items, past its end"},
      // ... and asked for 32 GiB on an element named by a long run of digits.
      {"digits.ply",
       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element 33333333333333333333333333 4\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
       {},
       "(an element's name starts with a letter)"},
      // PCL's PCDReader crashed on a vertical tab inside COUNT.
      {"vtab.pcd",
       std::string("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1\v 1\nWIDTH 3\nHEIGHT 1\n"
                   "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary\n") +
           std::string(36, '\0'),
       {"--reader", "cloud"},
       "holds a control or non-ASCII byte"},
      {"zero.ply",
       "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
       "0 0 0\n0.01 0 0\n",
       {"--reader", "cloud"},
       "has no points (width x height is 0)"},
      // ... and read a 3-byte x as a float.
      {"short.pcd",
       std::string("VERSION 0.7\nFIELDS x y z\nSIZE 3 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                   "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary\n") +
           std::string(33, '\0'),
       {"--reader", "cloud"},
       "SIZE of field x must be 1, 2, 4 or 8"},
  };
  for (const Case& c : cases) {
    std::ofstream(d + "/" + c.name, std::ios::binary) << c.bytes;
    std::vector<std::string> args = {"info", d + "/" + c.name, "--leaf", "0.01"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    auto r = test::run_cli(args);
    EXPECT_EQ(r.status, 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
  }
}
