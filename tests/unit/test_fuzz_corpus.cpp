// The fuzzers' seed corpus (tests/fuzz/corpus/<target>/) is made here: small
// valid inputs written by liboctomap, by graspmap's own writers and by hand.
// The test checks that every committed seed is accepted by the parser its
// target fuzzes, and that the seeds made here are all committed, byte for
// byte. To refresh the corpus after a format change:
//   GRASPMAP_WRITE_FUZZ_CORPUS=tests/fuzz/corpus build/bin/graspmap_tests --gtest_filter='FuzzCorpus.*'
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "graspmap/io/binvox.hpp"
#include "graspmap/io/builtin_shapes.hpp"
#include "graspmap/io/cloud.hpp"
#include "graspmap/io/mesh.hpp"
#include "graspmap/io/gripper_file.hpp"
#include "graspmap/io/map_ply.hpp"
#include "graspmap/io/octree_stream.hpp"
#include "graspmap/io/octree_write.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/plan/calibration.hpp"
#include "run_cli.hpp"

using namespace graspmap;
namespace fs = std::filesystem;

namespace {

const std::string kCorpus = std::string(GRASPMAP_SOURCE_DIR) + "/tests/fuzz/corpus";

octomap::OcTree small_tree(double h, bool with_free) {
  octomap::OcTree t(h);
  for (int k = -1; k <= 1; ++k)
    for (int j = -1; j <= 1; ++j)
      for (int i = -1; i <= 1; ++i)
        t.updateNode(octomap::OcTreeKey(uint16_t(i + 32768), uint16_t(j + 32768), uint16_t(k + 32768)), true, true);
  if (with_free)
    for (int i = 3; i < 6; ++i)
      t.updateNode(octomap::OcTreeKey(uint16_t(i + 32768), 32768, 32768), false, true);
  t.updateInnerOccupancy();
  return t;
}

std::string bt_bytes(const octomap::OcTree& t) {
  std::stringstream s;
  EXPECT_TRUE(const_cast<octomap::OcTree&>(t).writeBinary(s));
  return s.str();
}

std::string ot_bytes(const octomap::OcTree& t) {
  std::stringstream s;
  EXPECT_TRUE(t.write(s));
  return s.str();
}

// The map.ply of a real plan of a small box (32 surface voxels, 2 rolls).
std::string plan_map_ply(const std::vector<std::string>& options) {
  test::ScratchDir out;
  std::vector<std::string> args{"plan", "--target", "builtin:box:0.03x0.03x0.02", "--leaf", "0.01", "--rolls", "2",
                                "--gripper", "simple", "--threads", "1", "--formats", "ply", "--quiet",
                                "--out", out.str()};
  args.insert(args.end(), options.begin(), options.end());
  const test::CliResult r = test::run_cli(args);
  EXPECT_EQ(r.status, 0) << r.err;
  return test::slurp(out.str() + "/map.ply");
}

// target -> file name -> bytes
std::map<std::string, std::map<std::string, std::string>> seeds() {
  std::map<std::string, std::map<std::string, std::string>> s;
  s["fuzz_octree_bt"]["cube3.bt"] = bt_bytes(small_tree(0.1, false));
  s["fuzz_octree_bt"]["cube3_free.bt"] = bt_bytes(small_tree(0.05, true));
  {
    octomap::OcTree one(0.02);
    one.updateNode(octomap::OcTreeKey(32760, 32790, 32768), true, true);
    s["fuzz_octree_bt"]["one.bt"] = bt_bytes(one);
  }
  s["fuzz_octree_ot"]["cube3.ot"] = ot_bytes(small_tree(0.1, true));
  s["fuzz_octree_ot"]["color.ot"] =
      io::encode_color_octree("color.ot", 0.05, {{0, 0, 0}, {1, 0, 0}, {-3, 2, 1}},
                              {{{255, 0, 0}}, {{0, 255, 0}}, {{0, 0, 255}}});
  s["fuzz_gripper_json"]["minimal.json"] =
      R"({"name": "minimal", "region": {"width": 0.08, "depth": 0.04, "thickness": 0.02}})";
  s["fuzz_gripper_json"]["body.json"] =
      R"({"name": "two-boxes", "region": {"width": 0.0835, "depth": 0.0358, "thickness": 0.0191},
 "body": [{"min": [-0.06, -0.0358, -0.015], "max": [0.06, -0.005, 0.015]},
          {"min": [-0.02, -0.12, -0.02], "max": [0.02, -0.0358, 0.02]}]})";
  s["fuzz_params"]["m7_defaults.txt"] = "7\n";
  s["fuzz_params"]["m7_params.txt"] = "superimposition+coplanarity\nreward=2\npenalty=0\nbin_steps=50\nm1_weight=1e-1\n";
  s["fuzz_params"]["two_metrics.txt"] = "7,4\nzero_crossing=30.5\nbin_saturation=2\n";
  s["fuzz_builtin_spec"]["box.txt"] = "builtin:box:0.2x0.1x0.1\n0.05";
  s["fuzz_builtin_spec"]["cylinder.txt"] = "builtin:cylinder:0.1:0.3\n0.04";
  s["fuzz_builtin_spec"]["sphere.txt"] = "builtin:sphere:0.1\n0.03";
  s["fuzz_builtin_spec"]["satellite.txt"] = "builtin:satellite\n0.2";
  s["fuzz_binvox"]["small.binvox"] =
      std::string("#binvox 1\ndim 2 3 4\ntranslate -0.2 0 0.1\nscale 0.4\ndata\n") + std::string("\x00\x05\x01\x0a\x00\x09", 6);
  s["fuzz_mesh_obj"]["tetra.obj"] =
      "# a tetrahedron\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  s["fuzz_mesh_obj"]["quads.obj"] =
      "o box\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
      "usemtl a\nf 1 4 3 2\nf 5 6 7 8\nusemtl b\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  s["fuzz_mesh_stl"]["tetra_ascii.stl"] =
      "solid t\n"
      "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\n"
      "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\n"
      "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\n"
      "facet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\n"
      "endsolid t\n";
  {
    std::string b(80, '\0');  // binary STL: header, count, 50 bytes a facet
    const float tri[4][9] = {{0, 0, 0, 0, 1, 0, 1, 0, 0}, {0, 0, 0, 1, 0, 0, 0, 0, 1},
                             {0, 0, 0, 0, 0, 1, 0, 1, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    const uint32_t n = 4;
    b.append(reinterpret_cast<const char*>(&n), 4);
    for (const auto& t : tri) {
      const float normal[3] = {0, 0, 0};
      b.append(reinterpret_cast<const char*>(normal), 12);
      b.append(reinterpret_cast<const char*>(t), 36);
      b.append(2, '\0');
    }
    s["fuzz_mesh_stl"]["tetra_binary.stl"] = b;
  }
  s["fuzz_mesh_ply"]["tetra.ply"] =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  s["fuzz_cloud_pcd"]["ascii.pcd"] =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
      "COUNT 1 1 1\nWIDTH 6\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\nDATA ascii\n"
      "0 0 0\n0.01 0 0\n0 0.01 0\n0 0 0.01\n0.02 0.02 0.02\nnan nan nan\n";
  {
    std::string b = "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                    "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary\n";
    const float pts[3][4] = {{0, 0, 0, 1}, {0.05f, 0, 0, 2}, {0, 0.05f, 0.05f, 3}};
    b.append(reinterpret_cast<const char*>(pts), sizeof pts);
    s["fuzz_cloud_pcd"]["binary.pcd"] = b;
  }
  {
    // binary_compressed: sizes, then LZF of the fields one after another
    // (x x x y y y z z z); LZF literal runs only: a control byte n-1 < 32
    // followed by n bytes.
    std::string b = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                    "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary_compressed\n";
    const float soa[9] = {0, 0.05f, 0, 0, 0, 0.05f, 0, 0, 0.05f};
    const std::string raw(reinterpret_cast<const char*>(soa), sizeof soa);
    const std::string lzf = char(31) + raw.substr(0, 32) + char(3) + raw.substr(32);
    const uint32_t sizes[2] = {uint32_t(lzf.size()), uint32_t(raw.size())};
    b.append(reinterpret_cast<const char*>(sizes), sizeof sizes);
    b += lzf;
    s["fuzz_cloud_pcd"]["binary_compressed.pcd"] = b;
  }
  s["fuzz_cloud_ply"]["points.ply"] =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n0.01 0 0\n0 0.01 0\n0 0 0.01\n0.02 0.02 0.02\n";
  s["fuzz_builtin_spec"]["pyramid.txt"] = "builtin:pyramid\n0.05";
  s["fuzz_calibration"]["two_steps.json"] =
      "{\"format_version\": 1, \"protocol\": {\"force_max\": 20}, \"inputs\": [{\"path\": \"t.json\", \"sha256\": "
      "\"00\"}], \"curves\": [{\"metric\": \"m\", \"gripper\": \"g\", \"trials\": 3, \"successes\": 2, \"steps\": "
      "[[0.1, 0.2, 0.5, 2, 1], [0.4, 0.6, 1.0, 1, 1]]}]}\n";
  s["fuzz_binvox"]["full.binvox"] = std::string("#binvox 1\ndim 3 3 3\ndata\n") + std::string("\x01\x1b", 2);
  s["fuzz_map_ply"]["box.ply"] = plan_map_ply({});
  s["fuzz_map_ply"]["corridor_reach.ply"] =
      plan_map_ply({"--approach-clearance", "0.02", "--reach", "0", "0", "0", "0.02"});
  return s;
}

void accept(const std::string& target, const std::string& name, const std::string& bytes,
            const PluginRegistry& reg) {
  SCOPED_TRACE(target + "/" + name);
  if (target == "fuzz_octree_bt" || target == "fuzz_octree_ot") {
    io::OctreeHeader h;
    EXPECT_NO_THROW(io::validate_octree_bytes(bytes, name, &h));
    EXPECT_EQ(h.format == io::OctreeFormat::Full, target == "fuzz_octree_ot");
  } else if (target == "fuzz_gripper_json") {
    EXPECT_NO_THROW(io::parse_gripper_json(bytes, name));
  } else if (target == "fuzz_params") {
    std::istringstream in(bytes);
    std::string list, line;
    std::getline(in, list);
    std::vector<std::string> params;
    while (std::getline(in, line)) params.push_back(line);
    EXPECT_NO_THROW(select_metrics(reg, list, params));
  } else if (target == "fuzz_builtin_spec") {
    size_t nl = bytes.find('\n');
    ASSERT_NE(nl, std::string::npos);
    io::Shape s;
    EXPECT_NO_THROW(s = io::builtin_shape(bytes.substr(0, nl)));
    EXPECT_NO_THROW(io::check_leaf(s, std::stod(bytes.substr(nl + 1))));
  } else if (target == "fuzz_calibration") {
    EXPECT_NO_THROW(parse_calibration(bytes, name));
  } else if (target == "fuzz_binvox") {
    struct Sink {
      static int res(void*, double) { return GM_OK; }
      static int box(void*, const int32_t*, const uint32_t*) { return GM_OK; }
    };
    gm_voxel_sink sink{nullptr, Sink::res, Sink::box, nullptr, nullptr};
    io::BinvoxInfo info;
    EXPECT_NO_THROW(info = io::read_binvox(name, bytes, sink));
    EXPECT_GT(info.occupied, 0u);
  } else if (target == "fuzz_map_ply") {
    test::ScratchDir dir;
    std::ofstream(dir.str() + "/map.ply", std::ios::binary) << bytes;
    io::MapPlyData m;
    EXPECT_NO_THROW(m = io::read_map_ply(dir.str() + "/map.ply"));
    EXPECT_GT(m.voxels.size(), 0u);
  } else if (target.rfind("fuzz_mesh_", 0) == 0) {
    const std::string path = test::temp_dir() + "/seed." + target.substr(10);
    std::ofstream(path, std::ios::binary) << bytes;
    io::TriMesh m;
    EXPECT_NO_THROW(m = io::load_mesh(path, io::GeometryOptions{}));
    EXPECT_GE(m.triangles.size(), 4u);
    fs::remove_all(fs::path(path).parent_path());
  } else if (target.rfind("fuzz_cloud_", 0) == 0) {
    const std::string path = test::temp_dir() + "/seed." + target.substr(11);
    std::ofstream(path, std::ios::binary) << bytes;
    io::CloudOptions opt;
    opt.sor_k = 0;
    io::CloudResult r;
    EXPECT_NO_THROW(r = io::load_clouds({path}, opt));
    EXPECT_GE(r.points.size(), 3u);
    fs::remove_all(fs::path(path).parent_path());
  } else {
    ADD_FAILURE() << "a corpus folder without a known target; add its check here";
  }
}

}  // namespace

TEST(FuzzCorpus, SeedsAreMadeHereAndCommitted) {
  const char* out = std::getenv("GRASPMAP_WRITE_FUZZ_CORPUS");
  for (const auto& [target, files] : seeds())
    for (const auto& [name, bytes] : files) {
      if (out) {
        fs::create_directories(std::string(out) + "/" + target);
        std::ofstream(std::string(out) + "/" + target + "/" + name, std::ios::binary) << bytes;
      }
      EXPECT_LT(bytes.size(), 4096u) << target << "/" << name << ": keep seeds small";
      EXPECT_EQ(test::slurp(kCorpus + "/" + target + "/" + name), bytes)
          << target << "/" << name << " differs from the committed seed; refresh the corpus (see the top of this file)";
    }
}

TEST(FuzzCorpus, EveryCommittedSeedIsValidInput) {
  ASSERT_TRUE(fs::is_directory(kCorpus)) << kCorpus;
  PluginRegistry reg;
  reg.discover({GRASPMAP_PLUGIN_DIR});
  size_t n = 0;
  for (const auto& dir : fs::directory_iterator(kCorpus)) {
    if (!dir.is_directory()) continue;
    for (const auto& f : fs::directory_iterator(dir.path())) {
      accept(dir.path().filename().string(), f.path().filename().string(), test::slurp(f.path().string()), reg);
      ++n;
    }
  }
  EXPECT_GE(n, 25u);
}
