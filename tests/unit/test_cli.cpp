// The graspmap command as a user runs it: outputs, determinism across thread
// counts, independent recomputation of the reported grasps through
// liboctomap, round trips, and every bad-input refusal.
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "graspmap/io/colormap.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/scoring.h"
#include "backends/cuda/cuda_backend.hpp"
#include "graspmap/surface.hpp"
#include "backends/reference/octree_oracle.hpp"
#include "backends/reference/reference_probe.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"
#include "test_grids.hpp"

using namespace graspmap;
using nlohmann::json;

namespace {

// A bracket-like part written by liboctomap itself, by key: a plate with a
// rod standing on it, at leaf h.
std::string write_part_bt(const std::string& dir, double h) {
  octomap::OcTree t(h);
  for (int k = -4; k <= 30; ++k)
    for (int j = -25; j <= 25; ++j)
      for (int i = -25; i <= 25; ++i) {
        bool plate = k <= 0 && std::abs(i) <= 20 && std::abs(j) <= 12;
        bool rod = k > 0 && (i * i + j * j) <= 9;
        if (plate || rod)
          t.updateNode(octomap::OcTreeKey(uint16_t(i + 32768), uint16_t(j + 32768), uint16_t(k + 32768)), true, true);
      }
  t.updateInnerOccupancy();
  std::string path = dir + "/part.bt";
  EXPECT_TRUE(t.writeBinary(path));
  return path;
}

json without_run_fields(json j) {
  j.erase("engine");
  j.erase("run");
  j.erase("seconds");
  return j;
}

}  // namespace

TEST(Cli, PlanIsByteIdenticalForOneAndTwoThreads) {
  std::string d = test::temp_dir();
  for (const char* t : {"1", "2"}) {
    auto r = test::run_cli({"plan", "--target", "builtin:satellite", "--leaf", "0.02", "--gripper", "simple",
                            "--threads", t, "--out", d + "/t" + t, "--quiet"});
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_EQ(test::slurp(d + "/t1/map.ply"), test::slurp(d + "/t2/map.ply"));
  EXPECT_EQ(test::slurp(d + "/t1/map.ot"), test::slurp(d + "/t2/map.ot"));
  json a = json::parse(test::slurp(d + "/t1/grasps.json")), b = json::parse(test::slurp(d + "/t2/grasps.json"));
  EXPECT_EQ(a["engine"]["threads"], 1);
  EXPECT_EQ(b["engine"]["threads"], 2);
  EXPECT_EQ(without_run_fields(a), without_run_fields(b));
  EXPECT_EQ(a["grasps"].size(), 10u);
  EXPECT_GT(a["candidates_evaluated"].get<uint64_t>(), 10000u);
}

TEST(Cli, ReportedGraspsReproduceThroughLiboctomap) {
  const double h = 0.005;
  std::string d = test::temp_dir();
  std::string bt = write_part_bt(d, h);
  auto r = test::run_cli({"plan", "--target", bt, "--metric", "1,4,7", "--top", "8", "--threads", "2",
                          "--out", d + "/out", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  // The octree as the file holds it, read by liboctomap alone.
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(bt));
  OctreeOracle oracle{&tree};
  for (const char* metric : {"superimposition", "antipodal", "superimposition+coplanarity"}) {
    const std::string dir = d + "/out/" + metric;
    json j = json::parse(test::slurp(dir + "/grasps.json"));
    test::Ply ply = test::read_ply(dir + "/map.ply");
    ASSERT_EQ(j["target"]["resolution"].get<double>(), h);
    ASSERT_EQ(ply.count, j["target"]["surface_voxels"].get<size_t>());
    // The surface: rebuild it from the octree and compare with the map's vertices.
    VoxelSet set;
    set.leaf = h;
    for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
      if (tree.isNodeOccupied(*it)) {
        VoxelBox b;
        octomap::OcTreeKey key = it.getIndexKey();
        uint32_t size = 1u << (16 - it.getDepth());
        b.min = {int32_t(key[0]) - 32768, int32_t(key[1]) - 32768, int32_t(key[2]) - 32768};
        b.size[0] = b.size[1] = b.size[2] = size;
        set.boxes.push_back(b);
      }
    OccupancyGrid g = build_grid(set, 40);
    Surface s = extract_surface(g);
    ASSERT_EQ(s.voxels.size(), ply.count);
    for (size_t v = 0; v < ply.count; ++v) {
      ASSERT_EQ(float(voxel_centre(s.voxels[v], h).x), float(ply.columns["x"][v]));
      s.normals.push_back({ply.columns["nx"][v], ply.columns["ny"][v], ply.columns["nz"][v]});
    }
    Gripper gr = gripper_preset("robotiq-2f85", h);
    ProbeSetup st = make_probe_setup(gr, h, GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS | GM_NEEDS_NORMALS);
    std::vector<gm_ray> rays(st.rays());
    double scratch[1024];
    ASSERT_FALSE(j["grasps"].empty()) << metric;
    double last = 2;
    for (const json& gj : j["grasps"]) {
      Index3 v{gj["voxel"][0], gj["voxel"][1], gj["voxel"][2]};
      int64_t si = s.find(g, v.i, v.j, v.k);
      ASSERT_GE(si, 0);
      uint32_t roll = gj["roll_index"];
      Frame f = candidate_frame(voxel_centre(v, h), s.normals[size_t(si)], 0, roll, 4);
      EXPECT_EQ(gj["position"][0].get<double>(), f.o.x);
      EXPECT_EQ(gj["closing"][1].get<double>(), f.x.y);
      gm_probes p;
      probe_reference(g, s, st, f, oracle, p, rays.data());
      const json& t = gj["terms"];
      EXPECT_EQ(t["region_total"].get<uint32_t>(), p.region_total);
      EXPECT_EQ(t["region_occupied"].get<uint32_t>(), p.region_occupied);
      EXPECT_EQ(t["collisions"].get<uint32_t>(), p.collisions);
      EXPECT_EQ(t["hits"].get<uint32_t>(), p.hits);
      EXPECT_EQ(t["hits_with_normal"].get<uint32_t>(), p.hits_with_normal);
      double score = std::string(metric) == "superimposition" ? gm_m1(&p, 1, 10)
                     : std::string(metric) == "antipodal"     ? gm_m4(&p, 10, 45)
                                                              : gm_composite(0.5, gm_m1(&p, 1, 10),
                                                                             gm_m5(&p, gr.width, 10, 100, 5, 0.5, scratch));
      EXPECT_EQ(gj["score"].get<double>(), score) << metric;
      EXPECT_LE(gj["score"].get<double>(), last);
      last = gj["score"].get<double>();
      // The map value of that voxel is at least the grasp's score.
      EXPECT_GE(ply.columns["score"][size_t(si)], score);
    }
  }
}

TEST(Cli, MapOctreeRoundTripsThroughLiboctomap) {
  std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", "builtin:box:0.2x0.1x0.06", "--leaf", "0.01", "--metric", "1",
                          "--out", d, "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  test::Ply ply = test::read_ply(d + "/map.ply");
  std::unique_ptr<octomap::AbstractOcTree> at(octomap::AbstractOcTree::read(d + "/map.ot"));
  auto* ct = dynamic_cast<octomap::ColorOcTree*>(at.get());
  ASSERT_NE(ct, nullptr);
  EXPECT_EQ(ct->getResolution(), 0.01);
  size_t leaves = 0;
  for (auto it = ct->begin_leafs(); it != ct->end_leafs(); ++it) {
    ASSERT_EQ(it.getDepth(), 16u) << "a pruned leaf would average colours";
    ++leaves;
  }
  ASSERT_EQ(leaves, ply.count);
  for (size_t v = 0; v < ply.count; ++v) {
    Index3 idx{int32_t(std::floor(ply.columns["x"][v] / 0.01)), int32_t(std::floor(ply.columns["y"][v] / 0.01)),
               int32_t(std::floor(ply.columns["z"][v] / 0.01))};
    octomap::ColorOcTreeNode* n = ct->search(octomap::OcTreeKey(uint16_t(idx.i + 32768), uint16_t(idx.j + 32768),
                                                                uint16_t(idx.k + 32768)));
    ASSERT_NE(n, nullptr);
    ASSERT_TRUE(ct->isNodeOccupied(n));
    auto want = io::viridis(ply.columns["score"][v]);
    EXPECT_EQ(n->getColor().r, want[0]);
    EXPECT_EQ(n->getColor().g, want[1]);
    EXPECT_EQ(n->getColor().b, want[2]);
    EXPECT_EQ(ply.columns["red"][v], want[0]);
  }
  // Header comments echo the run's parameters.
  bool metric = false, resolution = false, penalty = false;
  for (const auto& c : ply.comments) {
    metric |= c == "graspmap metric=superimposition";
    resolution |= c == "graspmap resolution=0.01";
    penalty |= c == "graspmap penalty=10";
  }
  EXPECT_TRUE(metric && resolution && penalty);
}

TEST(Cli, LocalAnalysisGivesEveryRoll) {
  std::string d = test::temp_dir();
  // Top face of the 0.2 x 0.1 x 0.06 box (centred on the origin) at 1 cm.
  auto r = test::run_cli({"local", "--target", "builtin:box:0.2x0.1x0.06", "--leaf", "0.01", "--rolls", "6",
                          "--at", "0.005", "0.005", "0.025", "--out", d, "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  json j = json::parse(test::slurp(d + "/grasps.json"));
  ASSERT_EQ(j["grasps"].size(), 6u);
  std::vector<int> ranks;
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(j["grasps"][k]["roll_index"], k);
    EXPECT_DOUBLE_EQ(j["grasps"][k]["roll_deg"].get<double>(), 30.0 * double(k));
    ranks.push_back(j["grasps"][k]["rank"]);
  }
  std::sort(ranks.begin(), ranks.end());
  EXPECT_EQ(ranks, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  // Every roll's terms are whole, also where the score is settled at 0 (the
  // score floor stops counting there in plan): the reference path's.
  std::string dr = test::temp_dir();
  auto ref = test::run_cli({"local", "--target", "builtin:box:0.2x0.1x0.06", "--leaf", "0.01", "--rolls", "6", "--at",
                            "0.005", "0.005", "0.025", "--out", dr, "--quiet", "--backend", "reference"});
  ASSERT_EQ(ref.status, 0) << ref.err;
  json jr = json::parse(test::slurp(dr + "/grasps.json"));
  size_t zero = 0;
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(j["grasps"][k]["terms"], jr["grasps"][k]["terms"]) << "roll " << k;
    zero += j["grasps"][k]["score"].get<double>() == 0.0;
  }
  EXPECT_GT(zero, 0u);  // a settled roll is among them
  // Inside the material: refused, naming the nearest surface voxel.
  auto bad = test::run_cli({"local", "--target", "builtin:box:0.2x0.1x0.06", "--leaf", "0.01", "--at", "0.005",
                            "0.005", "0.005", "--out", d, "--quiet"});
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("nearest surface voxel"), std::string::npos) << bad.err;
  EXPECT_EQ(test::count_lines(bad.err), 1u) << bad.err;
}

TEST(Cli, ListingsAndInfo) {
  auto g = test::run_cli({"grippers"});
  EXPECT_EQ(g.status, 0);
  for (const char* n : {"simple", "robotiq-2f85", "yumi", "0.0835", "0.0358", "0.0191"})
    EXPECT_NE(g.out.find(n), std::string::npos) << n;
  auto p = test::run_cli({"plugins"});
  EXPECT_EQ(p.status, 0);
  for (const char* n : {"superimposition+coplanarity", "antipodal", "octomap", "builtin"})
    EXPECT_NE(p.out.find(n), std::string::npos) << n;
  auto i = test::run_cli({"info", "builtin:box", "--leaf", "0.01"});
  EXPECT_EQ(i.status, 0) << i.err;
  EXPECT_NE(i.out.find("resolution    0.01"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("occupied      6000 voxels"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("plan needs"), std::string::npos);
  auto v = test::run_cli({"--version"});
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find("graspmap "), std::string::npos);
  EXPECT_NE(v.out.find("\nbackends: cpu, reference, mpi"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find(graspmap::cuda_built() ? ", cuda (architectures " : ", cuda (not built"), std::string::npos) << v.out;
  for (const char* sub : {"plan", "local", "plugins", "grippers", "info"}) {
    auto h = test::run_cli({sub, "--help"});
    EXPECT_EQ(h.status, 0) << sub;
    EXPECT_NE(h.out.find("--"), std::string::npos) << sub;
  }
}

TEST(Cli, RealOctomapFileIsGuardedAndPlansWithAWideGripper) {
  const std::string geb = std::string(GRASPMAP_SHARED_DATA) + "/octomap/geb079.bt";
  if (!std::ifstream(geb)) GTEST_SKIP() << "shared data absent: " << geb << " (../shared/data is not beside the checkout)";
  for (const char* preset : {"simple", "robotiq-2f85", "yumi"}) {
    auto r = test::run_cli({"plan", "--target", geb, "--gripper", preset, "--quiet"});
    EXPECT_EQ(r.status, 1) << preset;
    EXPECT_NE(r.err.find("0.08"), std::string::npos) << r.err;
    EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  }
  std::string d = test::temp_dir();
  std::ofstream(d + "/wide.json") << R"({"name": "wide", "region": {"width": 0.8, "depth": 0.4, "thickness": 0.24},
    "body": [{"min": [0.4, 0, -0.12], "max": [0.48, 0.4, 0.12]}, {"min": [-0.48, 0, -0.12], "max": [-0.4, 0.4, 0.12]},
             {"min": [-0.48, -0.08, -0.12], "max": [0.48, 0, 0.12]}]})";
  auto r = test::run_cli({"plan", "--target", geb, "--gripper", d + "/wide.json", "--metric", "1", "--rolls", "2",
                          "--out", d + "/out", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  json j = json::parse(test::slurp(d + "/out/grasps.json"));
  EXPECT_EQ(j["target"]["resolution"].get<double>(), 0.08);
  EXPECT_EQ(j["target"]["occupied_voxels"].get<uint64_t>(), 185673u);  // liboctomap's own count, expanded
  EXPECT_EQ(j["gripper"]["name"], "wide");
}

TEST(Cli, BadInputsGetOneLineAndANonZeroExit) {
  std::string d = test::temp_dir();
  // An old output that a failing run must leave untouched.
  std::ofstream(d + "/grasps.json") << "old";
  std::ofstream(d + "/truncated.bt") << "# Octomap OcTree binary file\nid OcTree\nsize 100\nres 0.01\ndata\n\x03";
  std::ofstream(d + "/garbage.ot") << "not an octree at all";
  std::ofstream(d + "/bad.json") << "{\"region\": {\"width\": -1, \"depth\": 0.02, \"thickness\": 0.01}}";
  {
    octomap::OcTree empty(0.01);  // only free space
    empty.updateNode(octomap::point3d(0.1f, 0.1f, 0.1f), false);
    empty.writeBinary(d + "/empty.bt");
  }
  struct Case {
    std::vector<std::string> args;
    int status;
    const char* needle;
  };
  const std::string out = d;
  std::vector<Case> cases = {
      {{"plan", "--target", d + "/missing.bt", "--out", out}, 1, "missing.bt"},
      {{"plan", "--target", d + "/truncated.bt", "--out", out}, 1, "truncated.bt"},
      {{"plan", "--target", d + "/garbage.ot", "--out", out}, 1, "garbage.ot"},
      {{"plan", "--target", d + "/empty.bt", "--out", out}, 1, "no occupied voxel"},
      {{"plan", "--target", d + "/thing.xyz", "--out", out}, 1, "no reader"},
      {{"plan", "--gripper", "robotiq-3f", "--out", out}, 1, "unknown gripper 'robotiq-3f'"},
      {{"plan", "--gripper", d + "/bad.json", "--out", out}, 1, "width"},
      {{"plan", "--metric", "grip-o-matic", "--out", out}, 1, "unknown metric 'grip-o-matic'"},
      {{"plan", "--param", "bogus=1", "--out", out}, 1, "unknown parameter 'bogus'"},
      {{"plan", "--param", "penalty=-2", "--out", out}, 1, "out of range"},
      {{"plan", "--rolls", "0", "--out", out}, 1, "--rolls"},
      {{"plan", "--rolls", "256", "--out", out}, 1, "--rolls"},
      {{"plan", "--leaf", "-0.01", "--out", out}, 1, "--leaf"},
      {{"plan", "--target", "builtin:teapot", "--out", out}, 1, "builtin:teapot"},
      {{"plan", "--reader", "nosuch", "--out", out}, 1, "unknown reader"},
      {{"plan", "--roi", "5", "5", "5", "6", "6", "6", "--out", out}, 1, "--roi"},
      {{"plan", "--rolls", "abc"}, 2, "rolls"},
      {{"plan", "--bogus-option"}, 2, "bogus"},
      {{"plan", "--at"}, 2, ""},
      {{}, 2, ""},
  };
  for (const Case& c : cases) {
    auto r = test::run_cli(c.args);
    std::string joined;
    for (const auto& a : c.args) joined += a + " ";
    EXPECT_EQ(r.status, c.status) << joined << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << joined << "\n" << r.err;
    if (c.status == 1) {
      EXPECT_EQ(test::count_lines(r.err), 1u) << joined << "\n" << r.err;
    }
  }
  EXPECT_EQ(test::slurp(d + "/grasps.json"), "old");
  EXPECT_FALSE(std::ifstream(d + "/map.ply"));
}

TEST(Cli, InterruptExitsThreeAndWritesNothing) {
  std::string d = test::temp_dir();
  std::ofstream(d + "/grasps.json") << "old";
  // A run of many seconds, interrupted after one.
  auto r = test::run_cli({"plan", "--target", "builtin:satellite", "--leaf", "0.004", "--threads", "2",
                          "--out", d, "--quiet"},
                         "timeout --preserve-status -s INT 1");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
  EXPECT_EQ(test::slurp(d + "/grasps.json"), "old");
  EXPECT_FALSE(std::ifstream(d + "/map.ply"));
  EXPECT_FALSE(std::ifstream(d + "/map.ot"));
}
