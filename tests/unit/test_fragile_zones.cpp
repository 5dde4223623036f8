// Fragile zones (--fragile, graspmap/fragile.hpp): checked against a brute
// force that knows nothing of row spans: every fragile voxel (found from the
// specification alone) tested against every posed region and body box with
// box_contains. Asymmetric cases: one face of a box, not its mirror image.
#include <gtest/gtest.h>

#include <fnmatch.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspmap/plan/plan.hpp"
#include "graspmap/pose.hpp"
#include "run_cli.hpp"
#include "shared_data.hpp"

namespace graspmap {
namespace {

// A box narrow enough for the jaws, so that every metric (antipodal too)
// has positive candidates, and its +x face (x up to 0.04): the outer voxel
// layer, centres at x = 0.0375.
const char* kTarget = "builtin:box:0.08x0.06x0.05";
constexpr double kLeaf = 0.005, kFaceX = 0.035;
const char* kFaceBox = "box:0.035,-1,-1,1,1,1";

PlanRequest face_request(const std::string& metrics, GridLayout layout) {
  PlanRequest q;
  q.target.sources = {kTarget};
  q.target.leaf = kLeaf;
  q.metrics = metrics;
  q.rolls = 4;
  q.top = 40;
  q.threads = 2;
  q.layout = layout;
  q.plugin_dirs = {GRASPMAP_PLUGIN_DIR};
  add_fragile_spec(q.fragile, kFaceBox);
  return q;
}

// The occupied voxels whose centre has x >= kFaceX: the face, from the grid
// alone.
std::vector<Index3> face_voxels(const PreparedTarget& t) {
  std::vector<Index3> out;
  const GridShape& sh = t.grid.shape();
  t.grid.visit([&](const auto& g) {
    for (int64_t k = sh.min.k; k < sh.min.k + sh.nz; ++k)
      for (int64_t j = sh.min.j; j < sh.min.j + sh.ny; ++j)
        for (int64_t i = sh.min.i; i < sh.min.i + sh.nx; ++i)
          if (voxel_centre(int32_t(i), t.leaf) >= kFaceX && g.occupied(int32_t(i), int32_t(j), int32_t(k)))
            out.push_back({int32_t(i), int32_t(j), int32_t(k)});
  });
  return out;
}

// Whether the region or a body box of gripper g posed at f holds one of `voxels`.
bool touches(const Gripper& g, double h, const Frame& f, const std::vector<Index3>& voxels) {
  const double eps = 1e-6 * h;
  std::vector<Box> boxes{g.region()};
  boxes.insert(boxes.end(), g.body.begin(), g.body.end());
  for (const Index3& v : voxels) {
    const Vec3 c = voxel_centre(v, h);
    for (const Box& b : boxes)
      if (box_contains(b, f, eps, c.x, c.y, c.z)) return true;
  }
  return false;
}

Frame frame_of(const PreparedPlan& p, const SweepResult& r, uint64_t c, double standoff) {
  const uint32_t si = r.voxels[c / r.rolls];
  return candidate_frame(voxel_centre(p.target.surface.voxels[si], p.target.leaf), p.target.surface.normals[si],
                         standoff, uint32_t(c % r.rolls), r.rolls);
}

TEST(FragileZones, NoBestGraspTouchesTheFragileFaceOnAnyMetricOrLayout) {
  for (GridLayout layout : {GridLayout::Dense, GridLayout::Sparse}) {
    const PlanResult r = run_plan_request(face_request("1,2,3,4,5,6,7", layout));
    const PreparedPlan& p = *r.prepared;
    const std::vector<Index3> face = face_voxels(p.target);
    ASSERT_GT(face.size(), 50u);
    ASSERT_EQ(r.fragile.size(), r.sweep.candidates());
    for (size_t m = 0; m < r.metrics.size(); ++m) {
      ASSERT_FALSE(r.metrics[m].grasps.empty()) << p.metrics[m].name;
      for (const RankedGrasp& g : r.metrics[m].grasps) {
        EXPECT_FALSE(touches(p.gripper, p.target.leaf, g.frame, face))
            << "metric " << p.metrics[m].name << " layout " << layout_name(layout) << " rank " << g.rank;
        EXPECT_EQ(r.fragile[g.candidate], 0);
      }
      for (uint64_t c = 0; c < r.fragile.size(); ++c) {
        if (r.fragile[c]) {
          ASSERT_EQ(r.sweep.scores[m][c], 0.0);
        }
      }
    }
  }
}

TEST(FragileZones, TheFlagsAreTheBruteForceOnEveryCandidate) {
  const PlanResult r = run_plan_request(face_request("7", GridLayout::Dense));
  const PreparedPlan& p = *r.prepared;
  const std::vector<Index3> face = face_voxels(p.target);
  uint64_t flagged = 0;
  for (uint64_t c = 0; c < r.fragile.size(); ++c) {
    ASSERT_EQ(bool(r.fragile[c]), touches(p.gripper, p.target.leaf, frame_of(p, r.sweep, c, 0), face)) << c;
    flagged += r.fragile[c];
  }
  EXPECT_GT(flagged, 0u);
  EXPECT_LT(flagged, r.fragile.size());
  // The fragile map voxels: exactly the face's surface voxels.
  for (size_t v = 0; v < r.sweep.voxels.size(); ++v) {
    const Index3 x = p.target.surface.voxels[r.sweep.voxels[v]];
    EXPECT_EQ(bool(r.fragile_voxel[v]), voxel_centre(x.i, kLeaf) >= kFaceX);
  }
  // The sparse layout, the reference backend (its own brute force) and a
  // standoff give the same flags as the brute force here.
  PlanRequest q = face_request("7", GridLayout::Sparse);
  EXPECT_EQ(run_plan_request(q).fragile, r.fragile);
  q = face_request("7", GridLayout::Dense);
  q.backend = PlanBackend::Reference;
  EXPECT_EQ(run_plan_request(q).fragile, r.fragile);
  q = face_request("7", GridLayout::Dense);
  q.standoff = 0.004;
  const PlanResult s = run_plan_request(q);
  for (uint64_t c = 0; c < s.fragile.size(); ++c)
    ASSERT_EQ(bool(s.fragile[c]), touches(p.gripper, p.target.leaf, frame_of(p, s.sweep, c, 0.004), face)) << c;
}

TEST(FragileZones, WithoutASpecificationNothingIsFlagged) {
  PlanRequest q = face_request("7", GridLayout::Dense);
  q.fragile = FragileSpec{};
  const PlanResult r = run_plan_request(q);
  EXPECT_TRUE(r.fragile.empty());
  EXPECT_TRUE(r.fragile_voxel.empty());
}

// What the facade reports while preparing.
struct Warnings : PlanObserver {
  std::vector<std::string> patterns, boxes;
  std::vector<std::string> labels;
  void fragile_pattern_unmatched(const std::string& p, const std::vector<std::string>& l) override {
    patterns.push_back(p);
    labels = l;
  }
  void fragile_box_empty(const std::string& b) override { boxes.push_back(b); }
};

TEST(FragileZones, ABoxOutsideTheTargetIsReportedAndMarksNothing) {
  PlanRequest q = face_request("7", GridLayout::Dense);
  q.fragile = FragileSpec{};
  add_fragile_spec(q.fragile, "box:5,5,5,6,6,6");
  add_fragile_spec(q.fragile, "box:-1e300,-1e300,-1e300,-1e299,-1e299,-1e299");  // no index overflows
  Warnings w;
  PlanHooks h;
  h.observer = &w;
  const PlanResult r = run_plan_request(q, h);
  ASSERT_EQ(w.boxes, (std::vector<std::string>{"box:5,5,5,6,6,6", "box:-1e300,-1e300,-1e300,-1e299,-1e299,-1e299"}));
  for (uint8_t f : r.fragile) ASSERT_EQ(f, 0);
}

TEST(FragileZones, MalformedValuesAreOneLine) {
  FragileSpec s;
  EXPECT_THROW(add_fragile_spec(s, "box:1,2,3"), std::runtime_error);
  EXPECT_THROW(add_fragile_spec(s, "box:0,0,0,1,1,nan"), std::runtime_error);
  EXPECT_THROW(add_fragile_spec(s, "foil_*,,dish_*"), std::runtime_error);
  add_fragile_spec(s, "foil_*,dish_*");
  EXPECT_EQ(s.patterns, (std::vector<std::string>{"foil_*", "dish_*"}));
  add_fragile_spec(s, "box:1,1,1,0,0,0");  // corners in either order
  EXPECT_EQ(s.boxes.at(0).box.lo.x, 0.0);
  EXPECT_EQ(s.boxes.at(0).box.hi.x, 1.0);
}

TEST(FragileZones, ALabelFileMarksTheVoxelsItLists) {
  const PlanResult by_box = run_plan_request(face_request("7", GridLayout::Dense));
  const std::string path = test::temp_dir() + "/face.csv";
  {
    std::ofstream f(path);
    f << "i,j,k,material\n";
    for (const Index3& v : face_voxels(by_box.prepared->target)) f << v.i << "," << v.j << "," << v.k << ",face\n";
  }
  PlanRequest q = face_request("7", GridLayout::Dense);
  q.fragile = FragileSpec{};
  add_fragile_spec(q.fragile, path);
  EXPECT_EQ(run_plan_request(q).fragile, by_box.fragile);
  {
    std::ofstream f(path);
    f << "i,j,k\n1,2,3\nnot a row\n";
  }
  EXPECT_THROW(run_plan_request(q), std::runtime_error);
}

// A cube whose +x face is material foil_top and the rest paint, as OBJ + MTL.
std::string write_labelled_cube(const std::string& dir) {
  std::ofstream mtl(dir + "/cube.mtl");
  mtl << "newmtl paint\nKd 0.5 0.5 0.5\nnewmtl foil_top\nKd 1 0.8 0\n";
  std::ofstream obj(dir + "/cube.obj");
  obj << "mtllib cube.mtl\n";
  const double a = 0.1;
  for (int c = 0; c < 8; ++c) obj << "v " << ((c & 1) ? a : -a) << " " << ((c & 2) ? a : -a) << " " << ((c & 4) ? a : -a) << "\n";
  // Faces (1-based corners), outward counter-clockwise.
  obj << "usemtl paint\n"
      << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\n"
      << "usemtl foil_top\n"
      << "f 2 4 8 6\n";
  return dir + "/cube.obj";
}

TEST(FragileZones, AMaterialPatternMarksItsLabelledVoxels) {
  const std::string dir = test::temp_dir();
  PlanRequest q;
  q.target.sources = {write_labelled_cube(dir)};
  q.target.leaf = 0.01;
  q.metrics = "7";
  q.threads = 2;
  q.plugin_dirs = {GRASPMAP_PLUGIN_DIR};
  add_fragile_spec(q.fragile, "foil_*,dish_*");
  Warnings w;
  PlanHooks h;
  h.observer = &w;
  const PlanResult r = run_plan_request(q, h);
  const PreparedTarget& t = r.prepared->target;
  ASSERT_FALSE(t.label_names.empty());
  // dish_* matches nothing: reported with the materials found.
  EXPECT_EQ(w.patterns, std::vector<std::string>{"dish_*"});
  EXPECT_EQ(w.labels, t.label_names);
  size_t foil = 0;
  for (size_t v = 0; v < r.sweep.voxels.size(); ++v) {
    const uint32_t l = t.surface_label[r.sweep.voxels[v]];
    const bool is_foil = l != PreparedTarget::kNoLabel && t.label_names[l] == "foil_top";
    EXPECT_EQ(bool(r.fragile_voxel[v]), is_foil) << v;
    foil += is_foil;
  }
  EXPECT_GT(foil, 50u);
  ASSERT_FALSE(r.metrics[0].grasps.empty());
  for (const RankedGrasp& g : r.metrics[0].grasps) {
    const uint32_t l = t.surface_label[g.surface_index];
    EXPECT_FALSE(l != PreparedTarget::kNoLabel && t.label_names[l] == "foil_top") << g.rank;
  }
}

// The command: the warnings' wording, and the `fragile` term and map.ply
// property only in runs with --fragile.
TEST(FragileZones, TheCommandWritesFragileOnlyWhenAsked) {
  const std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", kTarget, "--leaf", "0.005", "--metric", "7",
                          "--threads", "2", "--formats", "ply,json", "--out", d + "/plain", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::slurp(d + "/plain/map.ply").find("fragile"), std::string::npos);
  EXPECT_EQ(test::slurp(d + "/plain/grasps.json").find("fragile"), std::string::npos);
  r = test::run_cli({"plan", "--target", kTarget, "--leaf", "0.005", "--metric", "7", "--threads",
                     "2", "--formats", "ply,json", "--fragile", kFaceBox, "--fragile", "box:5,5,5,6,6,6",
                     "--fragile", "foil_*", "--out", d + "/fragile"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("graspmap: warning: --fragile box:5,5,5,6,6,6 holds no voxel of the target; it marks "
                       "nothing\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("graspmap: warning: --fragile pattern 'foil_*' matches no material; the target has no "
                       "materials\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(test::slurp(d + "/fragile/map.ply").find("property uchar fragile\nend_header"), std::string::npos);
  const auto j = nlohmann::json::parse(test::slurp(d + "/fragile/grasps.json"));
  ASSERT_FALSE(j["grasps"].empty());
  for (const auto& g : j["grasps"]) EXPECT_EQ(g["terms"]["fragile"], false);
  r = test::run_cli({"plan", "--target", "builtin:box", "--fragile", "box:1,2", "--out", d + "/bad", "--quiet"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
}

// The cuda backend (its emulated device here) scores on the device and
// flags on the host: the same map as the cpu backend's, bit for bit.
TEST(FragileZones, TheCudaBackendGivesTheCpuMap) {
  const std::string d = test::temp_dir();
  std::vector<std::string> args{"plan",      "--target", kTarget,   "--leaf",    "0.005",   "--metric",
                                "1,7",       "--threads", "2",      "--fragile", kFaceBox,  "--formats",
                                "ply,json",  "--quiet",   "--out"};
  auto cpu = args, cuda = args;
  cpu.push_back(d + "/cpu");
  cuda.push_back(d + "/cuda");
  cuda.insert(cuda.end(), {"--backend", "cuda"});
  ASSERT_EQ(test::run_cli(cpu).status, 0);
  const auto r = test::run_cli(cuda, "GRASPMAP_CUDA_EMULATE=1");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* m : {"superimposition", "superimposition+coplanarity"}) {
    const std::string a = test::slurp(d + "/cpu/" + m + "/map.ply");
    ASSERT_NE(a.find("property uchar fragile"), std::string::npos);
    EXPECT_EQ(a, test::slurp(d + "/cuda/" + m + "/map.ply")) << m;
  }
}

// Cassini, its gold foil marked fragile: no best grasp lies on foil.
TEST(FragileZones, CassiniWithFoilFragileHasNoBestGraspOnFoil) {
  REQUIRE_SHARED("cassini/Cassini_NASA_model.obj");
  const std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", test::shared("cassini/Cassini_NASA_model.obj"), "--leaf", "0.04",
                          "--rolls", "2", "--roi", "-2", "-2", "-2", "2", "2", "2", "--fragile", "foil_*",
                          "--threads", "2", "--formats", "json", "--out", d + "/out", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("matches no material"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(test::slurp(d + "/out/grasps.json"));
  ASSERT_FALSE(j["grasps"].empty());
  for (const auto& g : j["grasps"]) {
    EXPECT_EQ(g["terms"]["fragile"], false);
    const std::string m = g.value("material", "");
    EXPECT_NE(fnmatch("foil_*", m.c_str(), 0), 0) << m;
  }
}

}  // namespace
}  // namespace graspmap
