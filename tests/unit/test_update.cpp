// `graspmap update`: for random edits of a target (voxels added and removed
// in a few places, a whole part added, a part removed), the updated map.ply
// and grasps.json equal a full plan's on the new target, byte for byte, on
// both layouts and 1 and 2 threads; the refusals are one line, exit 1, and
// write nothing. The pieces underneath are checked against brute force: the
// changed voxels, the influence bound, the state file's round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include "graspmap/influence.hpp"
#include "graspmap/io/octree_write.hpp"
#include "graspmap/io/run_state.hpp"
#include "graspmap/pose.hpp"
#include "run_cli.hpp"

using namespace graspmap;
namespace fs = std::filesystem;

namespace {

constexpr double kLeaf = 0.01;

using VoxelKey = std::tuple<int32_t, int32_t, int32_t>;  // (k, j, i): voxel order
using Voxels = std::set<VoxelKey>;

void add_box(Voxels& v, Index3 lo, Index3 hi) {
  for (int32_t k = lo.k; k <= hi.k; ++k)
    for (int32_t j = lo.j; j <= hi.j; ++j)
      for (int32_t i = lo.i; i <= hi.i; ++i) v.insert({k, j, i});
}

// An L-shaped block, asymmetric, with a rail a gripper can close on.
Voxels base_target() {
  Voxels v;
  add_box(v, {0, 0, 0}, {24, 14, 9});
  add_box(v, {0, 15, 0}, {7, 26, 9});
  add_box(v, {30, 4, 2}, {32, 6, 7});   // a rail beside the block
  add_box(v, {25, 4, 4}, {29, 6, 5});   // and its standoff
  return v;
}

// `n` voxels added next to the surface and `n` removed from it, at a few
// places chosen by `seed`.
Voxels edited(const Voxels& base, uint32_t seed, int places, int n) {
  Voxels v = base;
  std::mt19937 rng(seed);
  std::vector<VoxelKey> all(base.begin(), base.end());
  for (int p = 0; p < places; ++p) {
    const VoxelKey at = all[rng() % all.size()];
    for (int q = 0; q < n; ++q) {
      const int32_t dk = int32_t(rng() % 5) - 2, dj = int32_t(rng() % 5) - 2, di = int32_t(rng() % 5) - 2;
      const VoxelKey x{std::get<0>(at) + dk, std::get<1>(at) + dj, std::get<2>(at) + di};
      if (rng() % 2) v.insert(x); else v.erase(x);
    }
  }
  return v;
}

// `v` with a lug on the -y face.
Voxels with_lug(Voxels v) {
  add_box(v, {10, -6, 3}, {14, -1, 6});
  return v;
}

std::string write_target(const fs::path& dir, const std::string& name, const Voxels& v) {
  std::vector<Index3> idx;
  for (const auto& [k, j, i] : v) idx.push_back({i, j, k});
  const std::string path = (dir / (name + ".bt")).string();
  io::write_binary_octree(path, kLeaf, idx);
  return path;
}

std::string comparable_json(const std::string& path) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(test::slurp(path));
  j.erase("engine");
  j.erase("run");
  j.erase("seconds");
  return j.dump(1);
}

// The options every run of a case shares: several metrics (rays and
// normals among their needs), a standoff, 3 rolls, a second gripper.
// (With `depths`, those standoffs instead.)
std::vector<std::string> options(const std::string& layout, const std::string& threads,
                                 const std::string& metrics = "1,4,7", const std::string& depths = "") {
  std::vector<std::string> o = {"--gripper", "simple", "--metric", metrics, "--rolls", "3", "--layout", layout,
                                "--threads", threads, "--formats", "ply,json", "--quiet"};
  if (depths.empty())
    o.insert(o.end(), {"--standoff", "0.003"});
  else
    o.insert(o.end(), {"--depths", depths});
  return o;
}

std::vector<std::string> join(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const std::vector<std::string> kThesisMaps = {"superimposition", "antipodal", "superimposition+coplanarity"};

// Plans `before` with --state, then the full plan and the update of `after`,
// each with `extra` options (`extra_before` for the state's plan, `extra`
// when not given); expects identical outputs for every metric of `maps`;
// returns the update's summary.
std::string expect_update_equals_plan(const fs::path& dir, const std::string& before, const std::string& after,
                                      const std::string& layout, const std::string& threads,
                                      const std::vector<std::string>& extra = {},
                                      const std::vector<std::string>& maps = kThesisMaps,
                                      const std::optional<std::vector<std::string>>& extra_before = std::nullopt,
                                      const std::string& metrics = "1,4,7", const std::string& depths = "") {
  const std::string tag = layout + threads;
  const std::vector<std::string> o = join(options(layout, threads, metrics, depths), extra);
  const std::string old_run = (dir / ("old" + tag)).string(), full = (dir / ("full" + tag)).string(),
                    upd = (dir / ("upd" + tag)).string();
  auto r = test::run_cli(join({"plan", "--target", before, "--state", "--out", old_run},
                              extra_before ? join(options(layout, threads, metrics, depths), *extra_before) : o));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(old_run + "/state.gmstate"));
  r = test::run_cli(join({"plan", "--target", after, "--out", full}, o));
  EXPECT_EQ(r.status, 0) << r.err;
  std::vector<std::string> u = join({"update", "--from", old_run, "--target", after, "--out", upd}, o);
  u.erase(std::find(u.begin(), u.end(), "--quiet"));
  r = test::run_cli(u);
  EXPECT_EQ(r.status, 0) << r.err;
  for (const std::string& m : maps) {
    const std::string a = full + "/" + m, b = upd + "/" + m;
    const std::string ply = test::slurp(a + "/map.ply");
    EXPECT_GT(ply.size(), 1000u) << a;
    EXPECT_TRUE(ply == test::slurp(b + "/map.ply")) << m << " " << tag;
    EXPECT_EQ(comparable_json(a + "/grasps.json"), comparable_json(b + "/grasps.json")) << m << " " << tag;
  }
  return r.out;
}

// The fraction "(x%)" the update's summary line states, rescored / total.
double rescored_fraction(const std::string& out) {
  const size_t at = out.find("scored again (");
  return at == std::string::npos ? -1 : std::stod(out.substr(at + 14)) / 100;
}

// expect_update_equals_plan on both layouts at 1 and 2 threads, each
// update rescoring some of the candidates and reusing others.
void expect_partial_updates_equal_plans(const fs::path& dir, const std::string& before, const std::string& after,
                                        const std::vector<std::string>& extra = {}, const std::string& depths = "") {
  for (const char* layout : {"dense", "sparse"})
    for (const char* threads : {"1", "2"}) {
      const std::string out =
          expect_update_equals_plan(dir, before, after, layout, threads, extra, kThesisMaps, std::nullopt, "1,4,7", depths);
      const double f = rescored_fraction(out);
      EXPECT_GT(f, 0) << out;  // something changed
      EXPECT_LT(f, 1) << out;  // and much was reused
    }
}

}  // namespace

TEST(Update, RandomEditsGiveAFullPlansOutputsOnBothLayoutsAndThreadCounts) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  const std::string before = write_target(dir.path, "before", base);
  const std::string after = write_target(dir.path, "after", edited(base, 7, 3, 12));
  expect_partial_updates_equal_plans(dir.path, before, after);
}

TEST(Update, AWholePartAddedAndRemoved) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  const std::string a = write_target(dir.path, "a", base), b = write_target(dir.path, "b", with_lug(base));
  expect_update_equals_plan(dir.path / "add", a, b, "dense", "2");
  expect_update_equals_plan(dir.path / "remove", b, a, "sparse", "1");
}

TEST(Update, AnUnchangedTargetRescoresNothingAndChainsItsState) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  const std::string a = write_target(dir.path, "a", base);
  const std::string out = expect_update_equals_plan(dir.path, a, a, "dense", "2");
  EXPECT_EQ(rescored_fraction(out), 0) << out;
  // An update's own state (--state) serves the next update.
  const std::vector<std::string> o = options("dense", "2");
  const std::string b = write_target(dir.path, "b", edited(base, 3, 2, 10));
  const std::string first = (dir.path / "first").string(), second = (dir.path / "second").string(),
                    full = (dir.path / "fullb").string();
  ASSERT_EQ(test::run_cli(join({"update", "--from", (dir.path / "olddense2").string(), "--target", a, "--state",
                                "--out", first}, o)).status, 0);
  ASSERT_EQ(test::run_cli(join({"update", "--from", first, "--target", b, "--out", second}, o)).status, 0);
  ASSERT_EQ(test::run_cli(join({"plan", "--target", b, "--out", full}, o)).status, 0);
  EXPECT_TRUE(test::slurp(full + "/antipodal/map.ply") == test::slurp(second + "/antipodal/map.ply"));
}

namespace {

// A slab floating 10 voxels above the block's top face (k = 9): beyond the
// probes of the top face's candidates under it (their rays' growth reaches
// 7 voxels), inside their corridors.
Voxels with_canopy(const Voxels& base) {
  Voxels v = base;
  add_box(v, {8, 4, 19}, {12, 8, 19});
  return v;
}

nlohmann::json grasps_json(const fs::path& run, const std::string& map) {
  return nlohmann::json::parse(test::slurp((run / map / "grasps.json").string()));
}

}  // namespace

TEST(Update, AnApproachCorridorRescoresTheCandidatesWhoseCorridorAChangeCrosses) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  const std::string a = write_target(dir.path, "a", base);
  const std::string b = write_target(dir.path, "b", with_canopy(base));
  const std::vector<std::string> corridor = {"--approach-clearance", "0.13"};
  expect_partial_updates_equal_plans(dir.path / "add", a, b, corridor);
  // The canopy gone again: the candidates under it pass their corridor again.
  expect_update_equals_plan(dir.path / "remove", b, a, "sparse", "2", corridor);
  // With random edits besides (which reach most of this small target's candidates).
  const std::string c = write_target(dir.path, "c", with_canopy(edited(base, 7, 3, 12)));
  expect_update_equals_plan(dir.path / "edit", a, c, "dense", "2", corridor);
  expect_update_equals_plan(dir.path / "edit", c, a, "sparse", "1", corridor);
  // The canopy fails corridors that passed without it, so the reuse was put to the test.
  const auto failed = [&](const std::string& run) {
    return grasps_json(dir.path / run, "antipodal")["approach_corridor"]["candidates_failed"].get<uint64_t>();
  };
  EXPECT_GT(failed("add/fulldense1"), failed("remove/fullsparse2"));
}

TEST(Update, ConeAndReachFiltersGiveAFullPlansOutputs) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  const Voxels after = with_lug(edited(base, 5, 3, 12));
  const std::string a = write_target(dir.path, "a", base), b = write_target(dir.path, "b", after);
  const std::vector<std::string> filters = {"--approach-cone", "0", "0.3", "-1", "70", "--reach", "0.12", "0.1", "0.05",
                                            "0.16"};
  expect_partial_updates_equal_plans(dir.path, a, b, filters);
  // Both filters removed candidates, not all of them.
  const nlohmann::json g = grasps_json(dir.path / "fulldense1", "antipodal")["candidate_filters"];
  EXPECT_GT(g["approach_cone"]["candidates_filtered"].get<uint64_t>(), 0u) << g.dump();
  EXPECT_GT(g["reach"]["candidates_filtered"].get<uint64_t>(), 0u) << g.dump();
  EXPECT_GT(grasps_json(dir.path / "fulldense1", "antipodal")["candidates_evaluated"].get<uint64_t>(), 0u);
  // A state planned without filters serves an update with them, and back.
  expect_update_equals_plan(dir.path / "on", a, b, "dense", "2", filters, kThesisMaps, std::vector<std::string>{});
  expect_update_equals_plan(dir.path / "off", a, b, "sparse", "1", {}, kThesisMaps, filters);
}

TEST(Update, FragileZonesThatMoveOrStayGiveAFullPlansOutputs) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  const std::string a = write_target(dir.path, "a", base);
  const std::string b = write_target(dir.path, "b", edited(base, 9, 3, 12));
  const std::vector<std::string> zone = {"--fragile", "box:0.04,0.03,0,0.12,0.1,0.1"};
  const std::vector<std::string> moved = {"--fragile", "box:0.15,0.02,0.05,0.2,0.08,0.1"};
  expect_partial_updates_equal_plans(dir.path / "edit", a, b, zone);
  // The same target, the zone moved: what the zones' change reaches is scored again.
  const std::string out = expect_update_equals_plan(dir.path / "moved", a, a, "dense", "2", moved, kThesisMaps, zone);
  EXPECT_GT(rescored_fraction(out), 0) << out;
  EXPECT_LT(rescored_fraction(out), 1) << out;
  EXPECT_NE(grasps_json(dir.path / "moved/fulldense2", "antipodal").dump(),
            grasps_json(dir.path / "edit/fulldense2", "antipodal").dump());
  // Zones added to a state without them, and taken away.
  expect_update_equals_plan(dir.path / "added", a, b, "sparse", "1", zone, kThesisMaps, std::vector<std::string>{});
  expect_update_equals_plan(dir.path / "removed", a, b, "dense", "1", {}, kThesisMaps, zone);
}

TEST(Update, DepthsGiveAFullPlansOutputs) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  const std::string a = write_target(dir.path, "a", base), b = write_target(dir.path, "b", with_lug(base));
  const std::string c = write_target(dir.path, "c", edited(base, 13, 3, 12));
  const std::string depths = "-0.004,0.003,0.012";  // the deepest first: its probes reach least far out
  expect_partial_updates_equal_plans(dir.path / "part", a, b, {}, depths);
  expect_update_equals_plan(dir.path / "edit", a, c, "sparse", "2", {}, kThesisMaps, std::nullopt, "1,4,7", depths);
  // With fragile zones, whose flags are kept per depth.
  expect_update_equals_plan(dir.path / "fragile", a, c, "dense", "1", {"--fragile", "box:0.04,0.03,0,0.12,0.1,0.1"},
                            kThesisMaps, std::nullopt, "1,4,7", depths);
  // The depths were put to the test: the best grasps kept more than one of them.
  std::set<double> kept;
  const nlohmann::json full = grasps_json(dir.path / "part/fulldense1", "antipodal");
  for (const auto& g : full["grasps"]) kept.insert(g["standoff"].get<double>());
  EXPECT_GT(kept.size(), 1u);
}

TEST(Update, AMetricWithItsOwnTermsKeepsThemAndIsRescoredWholeWhenTheMassMoves) {
  if (!fs::exists(std::string(GRASPMAP_PLUGIN_DIR) + "/gm_metrics_wrench.so"))
    GTEST_SKIP() << "the wrench metric is built with Qhull";
  test::ScratchDir dir;
  const Voxels base = base_target();
  Voxels after = base;
  add_box(after, {2, 20, 10}, {5, 24, 11});  // a lug on the top, far from the region of interest
  const std::string a = write_target(dir.path, "a", base), b = write_target(dir.path, "b", after);
  const std::vector<std::string> maps = {"antipodal", "wrench"};
  // The metric's hulls are slow: the candidates of the rail's middle, where grasps score.
  const std::vector<std::string> rail = {"--roi", "0.29", "0.03", "0.02", "0.34", "0.08", "0.05"};
  // Unchanged: every term and score from the state.
  std::string out =
      expect_update_equals_plan(dir.path / "same", a, a, "dense", "2", rail, maps, std::nullopt, "4,8");
  EXPECT_EQ(rescored_fraction(out), 0) << out;
  // The grasps carry the metric's own terms, taken from the state.
  EXPECT_NE(test::slurp((dir.path / "same/upddense2/wrench/grasps.json").string()).find("epsilon"), std::string::npos);
  // Changed: the centre of mass moved, so every candidate is scored again, and the line says why.
  for (const char* layout : {"dense", "sparse"}) {
    out = expect_update_equals_plan(dir.path / "edit", a, b, layout, "2", rail, maps, std::nullopt, "4,8");
    EXPECT_EQ(rescored_fraction(out), 1) << out;
    EXPECT_NE(out.find("metric wrench reads the target's centre of mass"), std::string::npos) << out;
  }
}

TEST(Update, RefusalsAreOneLineExitOneAndWriteNothing) {
  test::ScratchDir dir;
  const std::string a = write_target(dir.path, "a", base_target());
  const std::string run = (dir.path / "run").string();
  const std::vector<std::string> o = {"--gripper", "simple", "--metric", "7", "--formats", "ply,json", "--quiet"};
  ASSERT_EQ(test::run_cli(join({"plan", "--target", a, "--state", "--out", run}, o)).status, 0);
  const std::string bad_version = (dir.path / "v9").string(), corrupt = (dir.path / "corrupt").string(),
                    not_state = (dir.path / "junk").string();
  fs::create_directories(bad_version), fs::create_directories(corrupt), fs::create_directories(not_state);
  std::string bytes = test::slurp(run + "/state.gmstate");
  std::string v9 = bytes;
  v9[8] = 9;
  dir.write("v9/state.gmstate", v9);
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  dir.write("corrupt/state.gmstate", flipped);
  dir.write("junk/state.gmstate", "hello");
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {join({"update", "--from", run, "--target", a, "--gripper", "yumi", "--metric", "7"}, {}), "gripper"},
      {join({"update", "--from", run, "--target", a, "--rolls", "5"}, {"--gripper", "simple"}), "rolls"},
      {join({"update", "--from", run, "--target", a, "--standoff", "0.01"}, {"--gripper", "simple"}), "standoff"},
      {join({"update", "--from", run, "--target", a, "--metric", "1"}, {"--gripper", "simple"}), "params_"},
      {join({"update", "--from", bad_version, "--target", a}, {"--gripper", "simple"}), "version 9"},
      {join({"update", "--from", corrupt, "--target", a}, {"--gripper", "simple"}), "corrupt"},
      {join({"update", "--from", not_state, "--target", a}, {"--gripper", "simple"}), "not a graspmap state file"},
      {join({"update", "--from", (dir.path / "nowhere").string(), "--target", a}, {"--gripper", "simple"}),
       "is not a folder"},
      {join({"update", "--from", run, "--target", a, "--depths", "0,0.01"}, {"--gripper", "simple", "--metric", "7"}),
       "depths none"},
      {join({"update", "--from", run, "--target", a, "--backend", "mpi"}, {"--gripper", "simple"}), "mpi"},
  };
  for (const Case& c : cases) {
    const std::string out = (dir.path / "out").string();
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--out", out, "--formats", "ply,json", "--quiet"});
    const auto r = test::run_cli(args);
    EXPECT_EQ(r.status, 1) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.says;
  }
}

TEST(Update, ChangedVoxelsAreTheSymmetricDifference) {
  std::mt19937 rng(11);
  auto random_runs = [&] {
    Voxels v;
    for (int q = 0; q < 400; ++q) v.insert({int32_t(rng() % 4), int32_t(rng() % 4), int32_t(rng() % 40) - 20});
    std::vector<VoxelRun> runs;
    for (const auto& [k, j, i] : v)
      if (!runs.empty() && runs.back().k == k && runs.back().j == j && runs.back().i1 == i)
        ++runs.back().i1;
      else
        runs.push_back({k, j, i, i + 1});
    return std::make_pair(v, runs);
  };
  const auto [a, ra] = random_runs();
  const auto [b, rb] = random_runs();
  Voxels diff;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::inserter(diff, diff.end()));
  const ChangedVoxels c(ra, rb, kLeaf);
  EXPECT_EQ(c.count(), diff.size());
  // Every one-voxel box touches exactly where the brute-force difference has a voxel.
  for (int32_t k = -1; k <= 4; ++k)
    for (int32_t j = -1; j <= 4; ++j)
      for (int32_t i = -22; i <= 22; ++i)
        EXPECT_EQ(c.touches(IndexRange{{i, j, k}, {i, j, k}}), diff.count({k, j, i}) == 1) << i << " " << j << " " << k;
  EXPECT_EQ(ChangedVoxels(ra, ra, kLeaf).count(), 0u);
}

TEST(Update, TheBoundHoldsEveryInfluenceBoxForAnyNormal) {
  Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  const ProbeSetup setup = make_probe_setup(g, kLeaf, GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS);
  const InfluenceSetup in(setup, {0.02}, 5, 4);
  std::mt19937 rng(5);
  std::normal_distribution<double> d;
  for (int t = 0; t < 200; ++t) {
    const Vec3 n = normalized(Vec3{d(rng), d(rng), d(rng)});
    const Index3 v{int32_t(rng() % 100) - 50, int32_t(rng() % 100), -int32_t(rng() % 100)};
    const IndexRange b = influence_bound(in, v);
    for (const IndexRange& r : candidate_influence(in, v, n))
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(r.lo[a], b.lo[a]);
        EXPECT_LE(r.hi[a], b.hi[a]);
      }
  }
}

// Points sampled inside every posed box a corridor at several depths reads
// (the region, each body box swept back by the clearance), at each roll and
// standoff, fall in a voxel that one of candidate_influence's boxes holds.
TEST(Update, TheInfluenceHoldsTheSweptCorridorAtEveryDepth) {
  Gripper g = gripper_preset("simple", kLeaf);
  const ProbeSetup setup = make_probe_setup(g, kLeaf, GM_NEEDS_REGION);  // no body: the corridor's boxes alone
  const double clearance = 0.07;
  const std::vector<double> standoffs = {0.004, -0.012};
  std::vector<Box> swept = g.body;
  for (Box& b : swept) b.lo.y -= clearance;
  const InfluenceSetup in(setup, standoffs, 3, 2, swept);
  std::vector<Box> read = swept;
  read.push_back(g.region());
  std::mt19937 rng(9);
  std::normal_distribution<double> d;
  std::uniform_real_distribution<double> u(0, 1);
  for (int t = 0; t < 40; ++t) {
    const Vec3 n = normalized(Vec3{d(rng), d(rng), d(rng)});
    const Index3 v{int32_t(rng() % 60) - 30, int32_t(rng() % 60), int32_t(rng() % 60)};
    const std::vector<IndexRange> boxes = candidate_influence(in, v, n);
    const IndexRange bound = influence_bound(in, v);
    for (double standoff : standoffs)
      for (uint32_t k = 0; k < 3; ++k) {
        const Frame f = candidate_frame(voxel_centre(v, kLeaf), n, standoff, k, 3);
        for (const Box& b : read)
          for (int p = 0; p < 50; ++p) {
            const double x = b.lo.x + u(rng) * (b.hi.x - b.lo.x), y = b.lo.y + u(rng) * (b.hi.y - b.lo.y),
                         z = b.lo.z + u(rng) * (b.hi.z - b.lo.z);
            const Vec3 w = f.o + x * f.x + y * f.y + z * f.z;
            const int64_t at[3] = {int64_t(std::floor(w.x / kLeaf)), int64_t(std::floor(w.y / kLeaf)),
                                   int64_t(std::floor(w.z / kLeaf))};
            const auto holds = [&](const IndexRange& r) {
              for (int a = 0; a < 3; ++a)
                if (at[a] < r.lo[a] || at[a] > r.hi[a]) return false;
              return true;
            };
            EXPECT_TRUE(std::any_of(boxes.begin(), boxes.end(), holds)) << t << " " << standoff << " " << k;
            EXPECT_TRUE(holds(bound)) << t;
          }
      }
  }
}

TEST(Update, StateFileRoundTrips) {
  io::RunState s;
  s.options = {{"leaf", "0.01"}, {"gripper", "simple"}};
  s.leaf = 0.01;
  s.occupied = {{-3, 2, -7, 4}, {-3, 3, 0, 1}, {5, -9, 100, 130}};
  s.rolls = 2;
  s.metrics = 2;
  s.voxels = {{-7, 2, -3}, {3, 2, -3}, {0, 3, -3}};
  s.normals = {{0, 0, 1}, {0.6, -0.8, 0}, {-1, 0, 0}};
  s.candidate = {1, 0, 1};
  ProbeTerms t;
  t.region_total = 300, t.collisions = 70000, t.hits_with_normal = 3;
  s.terms = {t, {}, {}, t};
  s.settled = {0, 1, 1, 0};
  s.scores = {{0.25, 0, 0, 1}, {-0.0 + 0.0, 0.5, 1e-300, 0.75}};
  s.fragile = {{-3, 2, -5, -4}, {7, 0, 2, 9}};
  s.fragile_candidates = {0, 1, 1, 0};
  s.centre_of_mass = {0.125, -3e-17, 2.5};
  s.radius_of_gyration = 0.3;
  s.corridor = {0, 300, 1, 70000};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.metric_terms = {{}, {0.5, 2, nan, 0, -1e-9, 3, 4, nan}};  // two terms per candidate
  const std::string bytes = io::encode_run_state(s);
  test::ScratchDir dir;
  const std::string path = dir.write("s.gmstate", bytes);
  const io::RunState r = io::read_run_state(path);
  EXPECT_EQ(r.options, s.options);
  EXPECT_EQ(r.leaf, s.leaf);
  ASSERT_EQ(r.occupied.size(), s.occupied.size());
  for (size_t x = 0; x < s.occupied.size(); ++x)
    EXPECT_TRUE(r.occupied[x].k == s.occupied[x].k && r.occupied[x].j == s.occupied[x].j &&
                r.occupied[x].i0 == s.occupied[x].i0 && r.occupied[x].i1 == s.occupied[x].i1);
  EXPECT_EQ(r.voxels, s.voxels);
  for (size_t x = 0; x < s.normals.size(); ++x)
    EXPECT_TRUE(r.normals[x].x == s.normals[x].x && r.normals[x].y == s.normals[x].y && r.normals[x].z == s.normals[x].z);
  EXPECT_EQ(r.candidate, s.candidate);
  EXPECT_EQ(r.terms, s.terms);
  EXPECT_EQ(r.settled, s.settled);
  EXPECT_EQ(r.scores, s.scores);
  ASSERT_EQ(r.fragile.size(), s.fragile.size());
  for (size_t x = 0; x < s.fragile.size(); ++x)
    EXPECT_TRUE(r.fragile[x].k == s.fragile[x].k && r.fragile[x].j == s.fragile[x].j &&
                r.fragile[x].i0 == s.fragile[x].i0 && r.fragile[x].i1 == s.fragile[x].i1);
  EXPECT_EQ(r.fragile_candidates, s.fragile_candidates);
  EXPECT_TRUE(r.centre_of_mass.x == s.centre_of_mass.x && r.centre_of_mass.y == s.centre_of_mass.y &&
              r.centre_of_mass.z == s.centre_of_mass.z);
  EXPECT_EQ(r.radius_of_gyration, s.radius_of_gyration);
  EXPECT_EQ(r.corridor, s.corridor);
  ASSERT_EQ(r.metric_terms.size(), 2u);
  EXPECT_TRUE(r.metric_terms[0].empty());
  ASSERT_EQ(r.metric_terms[1].size(), 8u);
  for (size_t x = 0; x < 8; ++x)
    EXPECT_TRUE(std::memcmp(&r.metric_terms[1][x], &s.metric_terms[1][x], sizeof(double)) == 0) << x;
  // Cut short anywhere: refused, never read past the end.
  for (size_t cut : {size_t(9), bytes.size() / 3, bytes.size() - 1}) {
    const std::string p = dir.write("cut.gmstate", bytes.substr(0, cut));
    EXPECT_THROW(io::read_run_state(p), std::runtime_error) << cut;
  }
}

TEST(Update, StateRecordsReadInOrderWithSkipsAndRefuseRunningPastTheEnd) {
  io::RunState s;
  s.options = {{"leaf", "0.01"}};
  s.leaf = 0.01;
  s.rolls = 3;
  s.metrics = 2;
  for (int32_t v = 0; v < 5; ++v) {
    s.voxels.push_back({v, 0, 0});
    s.normals.push_back({0, 0, 1});
    s.candidate.push_back(v != 2);  // four candidates, 12 records
  }
  for (uint32_t c = 0; c < 12; ++c) {
    ProbeTerms t;
    t.region_total = 1000 + c, t.hits = c * c, t.hits_with_normal = c % 3;
    s.terms.push_back(t);
    s.settled.push_back(uint8_t(c % 2));
    if (c == 0) s.scores.assign(2, {});
    s.scores[0].push_back(c % 4 ? 0.1 * c : 0.0);
    s.scores[1].push_back(1.0 / (1 + c));
  }
  test::ScratchDir dir;
  const std::string path = dir.write("s.gmstate", io::encode_run_state(s));
  io::OpenedRunState o = io::open_run_state(path);
  EXPECT_TRUE(o.head.terms.empty() && o.head.scores.empty());
  EXPECT_EQ(o.head.voxels, s.voxels);
  ASSERT_EQ(o.records.size(), 12u);
  // Read every third record, step over the others.
  for (uint32_t c = 0; c < 12; ++c) {
    if (c % 3) {
      o.records.skip();
      continue;
    }
    ProbeTerms t;
    uint8_t flag = 9;
    double scores[2];
    o.records.read(t, flag, scores);
    EXPECT_EQ(t, s.terms[c]) << c;
    EXPECT_EQ(flag, s.settled[c]) << c;
    EXPECT_EQ(scores[0], s.scores[0][c]) << c;
    EXPECT_EQ(scores[1], s.scores[1][c]) << c;
  }
  EXPECT_EQ(o.records.position(), 12u);
  EXPECT_NO_THROW(o.records.check_end());
  EXPECT_THROW(o.records.skip(), std::runtime_error);
  // Stopped short, the records are not all accounted for.
  io::OpenedRunState p = io::open_run_state(path);
  p.records.skip();
  EXPECT_THROW(p.records.check_end(), std::runtime_error);
  // Any one bit flipped after the checksum, in the four lanes' words or the
  // padded last one, is caught before anything is decoded.
  const std::string bytes = io::encode_run_state(s);
  ASSERT_GT(bytes.size(), 17u + 64u);
  for (size_t at = 17; at < bytes.size(); ++at)
    for (int bit : {0, 7}) {
      std::string flipped = bytes;
      flipped[at] = char(uint8_t(flipped[at]) ^ (1u << bit));
      EXPECT_THROW(io::open_run_state(dir.write("f.gmstate", flipped)), std::runtime_error) << at << " " << bit;
    }
}
