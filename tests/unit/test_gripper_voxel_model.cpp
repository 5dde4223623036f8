// Gripper files as voxel models (spec section 4, docs/grippers.md): a box
// gripper rasterised into a .bt (by liboctomap) and a .binvox (written here
// from the format's description), loaded back as a voxel-model gripper, must
// cover exactly the voxels of the original boxes, plan the same map, and
// refuse bad models in one line.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "graspmap/io/gripper_file.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"

using namespace graspmap;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// A dyadic lattice (1/256 m), so that every box face, cell bound and centre
// below is exact in double and no comparison sits on a rounding.
constexpr double kU = 1.0 / 256;

Box ubox(int x0, int y0, int z0, int x1, int y1, int z1) {
  return Box{{x0 * kU, y0 * kU, z0 * kU}, {x1 * kU, y1 * kU, z1 * kU}};
}

// An asymmetric gripper on that lattice, in units of kU: the left jaw (-x)
// reaches 4 voxels past D, and a stub behind the palm sits off-centre on x
// and z, so a mirrored or swapped axis moves voxels.
Gripper lattice_gripper() {
  Gripper g;
  g.name = "lattice";
  g.source = "test";
  g.width = 16 * kU, g.depth = 10 * kU, g.thickness = 6 * kU;
  g.body = {ubox(8, 0, -3, 10, 10, 3),    // right jaw
            ubox(-10, 0, -3, -8, 14, 3),  // left jaw, longer
            ubox(-10, -3, -5, 10, 0, 5),  // palm
            ubox(2, -8, -5, 6, -3, 1)};   // stub
  return g;
}

bool in_box(const Box& b, double x, double y, double z) {
  return x >= b.lo.x && x <= b.hi.x && y >= b.lo.y && y <= b.hi.y && z >= b.lo.z && z <= b.hi.z;
}

using Cell = std::tuple<int, int, int>;
constexpr int kRange = 24;  // cells -24..23 on each axis hold every box above

// The lattice cells (gripper frame, kU) whose centre is body: in a body box
// and not in the region. Brute force.
std::set<Cell> body_cells(const Gripper& g) {
  std::set<Cell> s;
  const Box r = g.region();
  for (int k = -kRange; k < kRange; ++k)
    for (int j = -kRange; j < kRange; ++j)
      for (int i = -kRange; i < kRange; ++i) {
        const double x = (i + 0.5) * kU, y = (j + 0.5) * kU, z = (k + 0.5) * kU;
        if (in_box(r, x, y, z)) continue;
        for (const Box& b : g.body)
          if (in_box(b, x, y, z)) {
            s.insert({i, j, k});
            break;
          }
      }
  return s;
}

std::set<Cell> region_cells(const Gripper& g) {
  std::set<Cell> s;
  const Box r = g.region();
  for (int k = -kRange; k < kRange; ++k)
    for (int j = -kRange; j < kRange; ++j)
      for (int i = -kRange; i < kRange; ++i)
        if (in_box(r, (i + 0.5) * kU, (j + 0.5) * kU, (k + 0.5) * kU)) s.insert({i, j, k});
  return s;
}

// Where a model lies: gripper axis a is sign[a] * model axis axis[a] (worked
// out by hand from the JSON's "axes", not by the code under test), and the
// gripper frame's origin is at `shift` (kU, gripper axes) in the model.
struct Placement {
  const char* label;
  const char* closing;
  const char* approach;
  int axis[3], sign[3];
  int shift[3];
};

// identity, and closing = -y, approach = +z, hence binormal = (-y) x z = -x.
const Placement kIdentity{"identity", "+x", "+y", {0, 1, 2}, {1, 1, 1}, {3, -5, 7}};
const Placement kRotated{"rotated", "-y", "+z", {1, 2, 0}, {-1, 1, -1}, {-6, 2, 11}};

// A gripper-frame cell in the model's lattice.
Cell to_model(const Placement& p, const Cell& c) {
  const int g[3] = {std::get<0>(c) + p.shift[0], std::get<1>(c) + p.shift[1], std::get<2>(c) + p.shift[2]};
  int m[3];
  for (int a = 0; a < 3; ++a) m[p.axis[a]] = p.sign[a] > 0 ? g[a] : -g[a] - 1;
  return {m[0], m[1], m[2]};
}

// The region (closing [-8,8], approach [0,10], binormal [-3,3] kU) in the
// model's coordinates, metres.
Box graspable_in_model(const Placement& p) {
  const int lo[3] = {-8, 0, -3}, hi[3] = {8, 10, 3};
  Box b;
  double mlo[3], mhi[3];
  for (int a = 0; a < 3; ++a) {
    const int l = lo[a] + p.shift[a], h = hi[a] + p.shift[a];
    mlo[p.axis[a]] = (p.sign[a] > 0 ? l : -h) * kU;
    mhi[p.axis[a]] = (p.sign[a] > 0 ? h : -l) * kU;
  }
  b.lo = {mlo[0], mlo[1], mlo[2]};
  b.hi = {mhi[0], mhi[1], mhi[2]};
  return b;
}

std::vector<Cell> model_cells(const Placement& p, const std::set<Cell>& gripper_cells) {
  std::vector<Cell> v;
  for (const Cell& c : gripper_cells) v.push_back(to_model(p, c));
  return v;
}

// By key, through liboctomap itself.
void write_bt(const std::string& path, const std::vector<Cell>& cells) {
  octomap::OcTree t(kU);
  for (const Cell& c : cells)
    t.updateNode(octomap::OcTreeKey(uint16_t(std::get<0>(c) + 32768), uint16_t(std::get<1>(c) + 32768),
                                    uint16_t(std::get<2>(c) + 32768)),
                 true, true);
  t.updateInnerOccupancy();
  ASSERT_TRUE(t.writeBinary(path));
}

std::string exact(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// binvox (io/include/graspmap/io/binvox.hpp): "dim" gives the x, z, y
// extents, voxel (x, y, z) is at x*Dz*Dy + z*Dy + y, edge = scale / max(dim),
// and a translate on the lattice keeps voxel 0 in cell translate / edge.
void write_binvox(const std::string& path, const std::vector<Cell>& cells) {
  int lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
  for (const Cell& c : cells) {
    const int m[3] = {std::get<0>(c), std::get<1>(c), std::get<2>(c)};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], m[a]), hi[a] = std::max(hi[a], m[a]);
  }
  const int n[3] = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  const int dmax = std::max(n[0], std::max(n[1], n[2]));
  std::vector<uint8_t> v(size_t(n[0]) * n[1] * n[2], 0);
  for (const Cell& c : cells)
    v[size_t(std::get<0>(c) - lo[0]) * n[2] * n[1] + size_t(std::get<2>(c) - lo[2]) * n[1] +
      size_t(std::get<1>(c) - lo[1])] = 1;
  std::string s = "#binvox 1\ndim " + std::to_string(n[0]) + " " + std::to_string(n[2]) + " " + std::to_string(n[1]) +
                  "\ntranslate " + exact(lo[0] * kU) + " " + exact(lo[1] * kU) + " " + exact(lo[2] * kU) +
                  "\nscale " + exact(dmax * kU) + "\ndata\n";
  for (size_t at = 0; at < v.size();) {
    size_t e = at;
    while (e < v.size() && e - at < 255 && v[e] == v[at]) ++e;
    s += char(v[at]);
    s += char(uint8_t(e - at));
    at = e;
  }
  std::ofstream(path, std::ios::binary) << s;
}

json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

// A voxel-model gripper file beside its model.
std::string write_model_json(const std::string& path, const std::string& model, const Box& box,
                             const Placement* p = nullptr) {
  json j = {{"name", "voxel-lattice"},
            {"voxel_model", model},
            {"graspable_box", {{"min", vec(box.lo)}, {"max", vec(box.hi)}}}};
  if (p && std::string(p->label) != "identity") j["axes"] = {{"closing", p->closing}, {"approach", p->approach}};
  std::ofstream(path) << j.dump(1);
  return path;
}

std::string write_box_json(const std::string& path, const Gripper& g) {
  json body = json::array();
  for (const Box& b : g.body) body.push_back({{"min", vec(b.lo)}, {"max", vec(b.hi)}});
  json j = {{"name", "box-lattice"},
            {"region", {{"width", g.width}, {"depth", g.depth}, {"thickness", g.thickness}}},
            {"body", body}};
  std::ofstream(path) << j.dump(1);
  return path;
}

// Writes `cells` (gripper frame) placed by `p` as NAME.bt or NAME.binvox and
// the gripper file NAME.json that names it; returns the JSON's path.
std::string write_model(const std::string& dir, const std::string& name, const std::string& ext, const Placement& p,
                        const std::set<Cell>& cells) {
  const std::vector<Cell> m = model_cells(p, cells);
  if (ext == ".bt")
    write_bt(dir + "/" + name + ext, m);
  else
    write_binvox(dir + "/" + name + ext, m);
  return write_model_json(dir + "/" + name + ".json", name + ext, graspable_in_model(p), &p);
}

bool dir_is_empty_or_absent(const std::string& d) { return !fs::exists(d) || fs::is_empty(d); }

}  // namespace

TEST(GripperVoxelModel, BtAndBinvoxReduceToExactlyTheVoxelsOfTheBoxes) {
  const Gripper ref = lattice_gripper();
  const std::set<Cell> body = body_cells(ref), region = region_cells(ref);
  ASSERT_EQ(body.size(), 2u * 10 * 6 + 2u * 14 * 6 + 20u * 3 * 10 + 4u * 5 * 6);
  std::set<Cell> with_region = body;  // a model that holds its graspable voxels too, as the thesis's did
  with_region.insert(region.begin(), region.end());
  const std::string d = test::temp_dir();
  int n = 0;
  for (const Placement* p : {&kIdentity, &kRotated})
    for (const char* ext : {".bt", ".binvox"})
      for (bool filled : {false, true}) {
        SCOPED_TRACE(std::string(p->label) + ext + (filled ? " with its region voxels" : ""));
        const std::string json_path =
            write_model(d, "m" + std::to_string(n++), ext, *p, filled ? with_region : body);
        std::string summary;
        const Gripper g = io::load_gripper_file(json_path, &summary);
        EXPECT_EQ(g.name, "voxel-lattice");
        EXPECT_EQ(g.source, json_path);
        EXPECT_EQ(g.width, ref.width);
        EXPECT_EQ(g.depth, ref.depth);
        EXPECT_EQ(g.thickness, ref.thickness);
        EXPECT_TRUE(body_cells(g) == body) << body_cells(g).size() << " body voxels, not " << body.size();
        EXPECT_TRUE(region_cells(g) == region);
        // Each part is one box: the stub, leaning on the palm, grows into
        // it rather than cutting it up.
        EXPECT_EQ(g.body.size(), 4u);
        for (const Box& b : g.body)
          for (int a = 0; a < 3; ++a) EXPECT_LT(b.lo[a], b.hi[a]);
        EXPECT_NE(summary.find("leaf 0.00390625 m: " + std::to_string(body.size()) + " body voxels in 4 boxes)"),
                  std::string::npos)
            << summary;
        EXPECT_EQ(summary.rfind("voxel model " + d + "/m", 0), 0u) << summary;
        EXPECT_NE(summary.find(std::string(ext) == ".bt" ? ".bt (bt, " : ".binvox (binvox, "), std::string::npos)
            << summary;
      }
}

TEST(GripperVoxelModel, TheReductionIsDeterministicAndASolidBoxIsOneBox) {
  VoxelSet solid;
  solid.leaf = kU;
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j < 5; ++j) solid.boxes.push_back({{-3, j, k}, {9, 1, 1}});  // x runs, as binvox sends them
  const Box box{{-2 * kU, 0, 0}, {4 * kU, 2 * kU, 7 * kU}};  // a slot through the whole block
  io::VoxelModelReduction r;
  const Gripper g = io::gripper_from_voxel_model(solid, box, io::ModelAxes{}, "block", "test", &r);
  EXPECT_EQ(r.occupied, 9u * 5 * 7);
  EXPECT_EQ(r.region, 6u * 2 * 7);
  EXPECT_EQ(r.body_voxels, r.occupied - r.region);
  // Left of the slot, right of it, and the rest behind it: 3 boxes.
  ASSERT_EQ(g.body.size(), 3u);
  EXPECT_EQ(r.boxes, 3u);
  const Gripper again = io::gripper_from_voxel_model(solid, box, io::ModelAxes{}, "block", "test");
  ASSERT_EQ(again.body.size(), g.body.size());
  for (size_t b = 0; b < g.body.size(); ++b)
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(again.body[b].lo[a], g.body[b].lo[a]);
      EXPECT_EQ(again.body[b].hi[a], g.body[b].hi[a]);
    }
  // The frame's origin is the centre of the box's palm-side face.
  EXPECT_EQ(g.width, 6 * kU);
  EXPECT_EQ(g.depth, 2 * kU);
  EXPECT_EQ(g.thickness, 7 * kU);
  EXPECT_EQ(g.body[0].lo.x, -3 * kU - kU);  // model x = -3 voxels, origin at x = kU

  // Without the slot in it: one box, the whole block.
  VoxelSet one;
  one.leaf = kU;
  one.boxes.push_back({{0, 0, 0}, {4, 4, 4}});  // one pruned octree leaf
  one.boxes.push_back({{4, 0, 0}, {4, 4, 4}});
  // A graspable box that holds no voxel centre takes no voxel from the body.
  const Gripper b =
      io::gripper_from_voxel_model(one, Box{{0, 0, 0}, {kU / 4, kU / 4, kU / 4}}, io::ModelAxes{}, "b", "test");
  ASSERT_EQ(b.body.size(), 1u);
  EXPECT_EQ(b.body[0].hi.x - b.body[0].lo.x, 8 * kU);
}

// (b): the asymmetry is where the box gripper has it, and a model read with
// a wrong axis (the closing axis reversed: a half turn about the approach)
// is a different gripper.
TEST(GripperVoxelModel, AnAsymmetricModelKeepsItsSidesAndAWrongAxisIsSeen) {
  const Gripper ref = lattice_gripper();
  const std::set<Cell> body = body_cells(ref);
  const std::string d = test::temp_dir();
  for (const char* ext : {".bt", ".binvox"}) {
    SCOPED_TRACE(ext);
    const Gripper g = io::load_gripper_file(write_model(d, std::string("asym") + (ext + 1), ext, kRotated, body));
    // The longer jaw is the left one (-x), 14 voxels long; the stub is at +x, z < 0.
    double left_tip = -1, right_tip = -1;
    for (const Box& b : g.body) {
      if (b.hi.x <= -ref.width / 2) left_tip = std::max(left_tip, b.hi.y);
      if (b.lo.x >= ref.width / 2) right_tip = std::max(right_tip, b.hi.y);
    }
    EXPECT_EQ(left_tip, 14 * kU);
    EXPECT_EQ(right_tip, 10 * kU);
    EXPECT_EQ(body_cells(g).count({4, -8, -5}), 1u);  // stub
    EXPECT_EQ(body_cells(g).count({-5, -8, -5}), 0u);
    EXPECT_EQ(body_cells(g).count({4, -8, 3}), 0u);

    // The same file read with the closing axis reversed ("+y" for "-y", so
    // the binormal turns too): the jaws and the stub swap sides.
    json j = json::parse(test::slurp(d + "/asym" + (ext + 1) + ".json"));
    j["axes"]["closing"] = "+y";
    std::ofstream(d + "/asym-turned.json") << j.dump();
    const Gripper t = io::load_gripper_file(d + "/asym-turned.json");
    EXPECT_EQ(t.width, ref.width);
    EXPECT_FALSE(body_cells(t) == body);
    // ...and with two axes swapped it is another gripper again.
    j["axes"] = {{"closing", "+z"}, {"approach", "-y"}};
    std::ofstream(d + "/asym-swapped.json") << j.dump();
    bool same = false;
    try {
      same = body_cells(io::load_gripper_file(d + "/asym-swapped.json")) == body;
    } catch (const std::runtime_error&) {
    }
    EXPECT_FALSE(same);
  }
}

// (a) through the command: the voxel-model grippers (.bt as given, .binvox
// rotated and moved) plan the same map as the box gripper they came from.
TEST(GripperVoxelModel, PlansTheSameMapAsTheBoxGripper) {
  const Gripper ref = lattice_gripper();
  const std::set<Cell> body = body_cells(ref);
  const std::string d = test::temp_dir();
  const std::string boxes = write_box_json(d + "/boxes.json", ref);
  const std::string bt = write_model(d, "model-bt", ".bt", kIdentity, body);
  const std::string bv = write_model(d, "model-binvox", ".binvox", kRotated, body);
  auto plan = [&](const std::string& gripper, const std::string& out) {
    return test::run_cli({"plan", "--target", "builtin:cylinder:0.02:0.1", "--leaf", "0.005", "--gripper", gripper,
                          "--metric", "1,5,7", "--rolls", "4", "--threads", "2", "--formats", "ply,json", "--out",
                          d + "/" + out});
  };
  const auto a = plan(boxes, "boxes");
  ASSERT_EQ(a.status, 0) << a.err;
  // The comparison can see the body: the same gripper mirrored (its longer
  // jaw and its stub on the other side) maps differently.
  Gripper mirrored = ref;
  for (Box& b : mirrored.body) {
    const double lo = b.lo.x;
    b.lo.x = -b.hi.x;
    b.hi.x = -lo;
  }
  ASSERT_EQ(plan(write_box_json(d + "/mirrored.json", mirrored), "mirrored").status, 0);
  bool differs = false;
  for (const auto& e : fs::directory_iterator(d + "/boxes"))
    if (e.is_directory())
      differs = differs || test::read_ply(e.path().string() + "/map.ply").columns.at("score") !=
                               test::read_ply(d + "/mirrored/" + e.path().filename().string() + "/map.ply")
                                   .columns.at("score");
  EXPECT_TRUE(differs);
  for (const auto& [json_path, out] : {std::pair{bt, "bt"}, std::pair{bv, "binvox"}}) {
    SCOPED_TRACE(out);
    const auto r = plan(json_path, out);
    ASSERT_EQ(r.status, 0) << r.err;
    // The summary names the model, its leaf and what it reduced to.
    EXPECT_NE(r.out.find("gripper  voxel-lattice (W 0.0625, D 0.0390625, T 0.0234375 m), 4 rolls; voxel model "),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("leaf 0.00390625 m: " + std::to_string(body.size()) + " body voxels in 4 boxes"),
              std::string::npos)
        << r.out;
    size_t metrics = 0;
    for (const auto& e : fs::directory_iterator(d + "/boxes")) {
      if (!e.is_directory()) continue;
      const std::string m = e.path().filename().string();
      SCOPED_TRACE(m);
      ++metrics;
      const test::Ply p = test::read_ply(e.path().string() + "/map.ply");
      const test::Ply q = test::read_ply(d + "/" + out + "/" + m + "/map.ply");
      ASSERT_EQ(p.count, q.count);
      ASSERT_GT(p.count, 100u);
      for (const std::string col : {"x", "y", "z", "score", "best_roll", "score_r0", "score_r1", "score_r2",
                                    "score_r3"})
        EXPECT_TRUE(p.columns.at(col) == q.columns.at(col)) << col;
      const auto& s = p.columns.at("score");
      EXPECT_GT(*std::max_element(s.begin(), s.end()), 0.0);
      const json gj = json::parse(test::slurp(d + "/" + out + "/" + m + "/grasps.json"));
      EXPECT_EQ(gj["gripper"]["name"], "voxel-lattice");
      EXPECT_EQ(gj["gripper"]["body"].size(), 4u);
    }
    EXPECT_EQ(metrics, 3u);
  }
  // `info` reports it too.
  const auto i = test::run_cli({"info", "builtin:box", "--leaf", "0.01", "--gripper", bt});
  ASSERT_EQ(i.status, 0) << i.err;
  EXPECT_NE(i.out.find("gripper       voxel-lattice (W 0.0625, D 0.0390625, T 0.0234375 m), 4 body boxes; voxel "
                       "model "),
            std::string::npos)
      << i.out;
}

// (c): bad models, one line each, exit status 1, nothing written.
TEST(GripperVoxelModel, BadModelsAreRefusedInOneLine) {
  const Gripper ref = lattice_gripper();
  const std::set<Cell> body = body_cells(ref);
  const std::string d = test::temp_dir();
  const Box box = graspable_in_model(kIdentity);
  write_model(d, "good", ".bt", kIdentity, body);
  write_model_json(d + "/missing.json", "nowhere.bt", box);
  std::ofstream(d + "/corrupt.bt") << "# Octomap OcTree binary file\nid OcTree\nsize 100\nres 0.01\ndata\n\x03";
  write_model_json(d + "/corrupt.json", "corrupt.bt", box);
  std::ofstream(d + "/corrupt.binvox") << "#binvox 1\ndim 4 4 4\ndata\n\x01";
  write_model_json(d + "/corrupt-binvox.json", "corrupt.binvox", box);
  {
    octomap::OcTree empty(kU);  // free space only
    empty.updateNode(octomap::point3d(0.01f, 0.01f, 0.01f), false);
    empty.writeBinary(d + "/empty.bt");
  }
  write_model_json(d + "/empty.json", "empty.bt", box);
  write_model_json(d + "/outside.json", "good.bt", Box{{1, 1, 1}, {1.1, 1.1, 1.1}});
  Box partly = box;
  partly.hi.y += 20 * kU;
  write_model_json(d + "/partly.json", "good.bt", partly);
  Box flat = box;
  flat.hi.z = flat.lo.z;
  write_model_json(d + "/flat.json", "good.bt", flat);
  Box all = box;  // holds every voxel of the model
  all.lo = {-10 * kU + 3 * kU, -8 * kU - 5 * kU, -5 * kU + 7 * kU};
  all.hi = {10 * kU + 3 * kU, 14 * kU - 5 * kU, 5 * kU + 7 * kU};
  write_model_json(d + "/all.json", "good.bt", all);
  {
    // A 3D checkerboard: 10 x 10 x 2 voxels, no two of them side by side.
    std::vector<Cell> cells;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 10; ++j)
        for (int i = 0; i < 10; ++i)
          if ((i + j + k) % 2 == 0) cells.push_back({i, j, k});
    write_bt(d + "/checker.bt", cells);
    write_model_json(d + "/checker.json", "checker.bt", Box{{3 * kU, 3 * kU, 0}, {5 * kU, 5 * kU, kU}});
  }
  std::ofstream(d + "/both.json") << R"({"voxel_model": "good.bt", "graspable_box": {"min": [0,0,0], "max": [0.01,0.01,0.01]},
    "region": {"width": 0.05, "depth": 0.02, "thickness": 0.01}})";
  std::ofstream(d + "/nobox.json") << R"({"voxel_model": "good.bt"})";
  std::ofstream(d + "/badaxes.json") << R"({"voxel_model": "good.bt", "graspable_box": {"min": [0,0,0], "max": [0.01,0.01,0.01]},
    "axes": {"closing": "+x", "approach": "-x"}})";
  std::ofstream(d + "/badaxis.json") << R"({"voxel_model": "good.bt", "graspable_box": {"min": [0,0,0], "max": [0.01,0.01,0.01]},
    "axes": {"closing": "up"}})";
  std::ofstream(d + "/texture.png") << "not a model";
  write_model_json(d + "/png.json", "texture.png", box);

  struct Case {
    std::string gripper;
    std::vector<const char*> needles;
  };
  const std::vector<Case> cases = {
      {d + "/missing.json", {"missing.json", "nowhere.bt", "No such file"}},
      {d + "/corrupt.json", {"corrupt.json", "corrupt.bt"}},
      {d + "/corrupt-binvox.json", {"corrupt-binvox.json", "corrupt.binvox"}},
      {d + "/empty.json", {"empty.json", "empty.bt", "no occupied voxel"}},
      {d + "/outside.json", {"outside.json", "good.bt", "not inside the model's bounding box"}},
      {d + "/partly.json", {"partly.json", "not inside the model's bounding box"}},
      {d + "/flat.json", {"flat.json", "is empty"}},
      {d + "/all.json", {"all.json", "no body"}},
      {d + "/checker.json", {"checker.json", "checker.bt", "merge into 98 boxes", "more than the 64 supported", "coarser"}},
      {d + "/both.json", {"both.json", "not both"}},
      {d + "/nobox.json", {"nobox.json", "graspable_box"}},
      {d + "/badaxes.json", {"badaxes.json", "different model axes"}},
      {d + "/badaxis.json", {"badaxis.json", "\"closing\" must be one of"}},
      {d + "/png.json", {"png.json", "texture.png", ".binvox"}},
      {d + "/good.bt", {"good.bt", "voxel model", "graspable box", "\"voxel_model\": \"good.bt\""}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.gripper);
    const std::string out = d + "/out";
    const auto r = test::run_cli({"plan", "--target", "builtin:box:0.1x0.1x0.05", "--leaf", "0.01", "--gripper",
                                  c.gripper, "--out", out});
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("graspmap: error: ", 0), 0u) << r.err;
    for (const char* n : c.needles) EXPECT_NE(r.err.find(n), std::string::npos) << n << " in " << r.err;
    EXPECT_TRUE(dir_is_empty_or_absent(out));
    EXPECT_EQ(r.out, "");
  }
  // The good one next to them plans.
  const auto ok = test::run_cli({"plan", "--target", "builtin:box:0.1x0.1x0.05", "--leaf", "0.01", "--gripper",
                                 d + "/good.json", "--formats", "json", "--out", d + "/out", "--quiet"});
  EXPECT_EQ(ok.status, 0) << ok.err;
}
