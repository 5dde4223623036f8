// `graspmap update`: for random edits of a target (voxels added and removed
// in a few places, a whole part added, a part removed), the updated map.ply
// and grasps.json equal a full plan's on the new target, byte for byte, on
// both layouts and 1 and 2 threads; the refusals are one line, exit 1, and
// write nothing. The pieces underneath are checked against brute force: the
// changed voxels, the influence bound, the state file's round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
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
std::vector<std::string> options(const std::string& layout, const std::string& threads) {
  return {"--gripper", "simple", "--metric", "1,4,7", "--rolls", "3", "--standoff", "0.003", "--layout", layout,
          "--threads", threads, "--formats", "ply,json", "--quiet"};
}

std::vector<std::string> join(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Plans `before` with --state, then the full plan and the update of `after`;
// expects identical outputs for every metric; returns the update's summary.
std::string expect_update_equals_plan(const fs::path& dir, const std::string& before, const std::string& after,
                                      const std::string& layout, const std::string& threads) {
  const std::string tag = layout + threads;
  const std::vector<std::string> o = options(layout, threads);
  const std::string old_run = (dir / ("old" + tag)).string(), full = (dir / ("full" + tag)).string(),
                    upd = (dir / ("upd" + tag)).string();
  auto r = test::run_cli(join({"plan", "--target", before, "--state", "--out", old_run}, o));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(old_run + "/state.gmstate"));
  r = test::run_cli(join({"plan", "--target", after, "--out", full}, o));
  EXPECT_EQ(r.status, 0) << r.err;
  std::vector<std::string> u = join({"update", "--from", old_run, "--target", after, "--out", upd}, o);
  u.erase(std::find(u.begin(), u.end(), "--quiet"));
  r = test::run_cli(u);
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* m : {"superimposition", "antipodal", "superimposition+coplanarity"}) {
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

}  // namespace

TEST(Update, RandomEditsGiveAFullPlansOutputsOnBothLayoutsAndThreadCounts) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  const std::string before = write_target(dir.path, "before", base);
  const std::string after = write_target(dir.path, "after", edited(base, 7, 3, 12));
  for (const char* layout : {"dense", "sparse"})
    for (const char* threads : {"1", "2"}) {
      const std::string out = expect_update_equals_plan(dir.path, before, after, layout, threads);
      const double f = rescored_fraction(out);
      EXPECT_GT(f, 0) << out;  // something changed
      EXPECT_LT(f, 1) << out;  // and much was reused
    }
}

TEST(Update, AWholePartAddedAndRemoved) {
  test::ScratchDir dir;
  const Voxels base = base_target();
  Voxels with_part = base;
  add_box(with_part, {10, -6, 3}, {14, -1, 6});  // a lug on the -y face
  const std::string a = write_target(dir.path, "a", base), b = write_target(dir.path, "b", with_part);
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
      {join({"update", "--from", run, "--target", a, "--fragile", "box:0,0,0,0.1,0.1,0.1"}, {"--gripper", "simple"}),
       "--fragile"},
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
  // plan --state refuses what no state can stand for.
  const auto r = test::run_cli(join({"plan", "--target", a, "--state", "--fragile", "box:0,0,0,0.1,0.1,0.1", "--out",
                                     (dir.path / "f").string()}, o));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--fragile"), std::string::npos) << r.err;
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
  const InfluenceSetup in(setup, 0.02, 5, 4);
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
