// --depths (PlanRequest::depths): every candidate scored at each standoff,
// the best kept per metric, voxel and roll. Checked against sweeps at one
// standoff each (the depth blocks), against the reference backend's octree
// walk at every depth, on a rod narrower than the jaw depth (which scores
// higher when the gripper may back away), and through the command's outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "graspmap/plan/plan.hpp"
#include "graspmap/pose.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"

namespace graspmap {
namespace {

// A rod of 2 cm diameter, narrower than robotiq-2f85's jaw depth (3.58 cm).
const char* kRod = "builtin:cylinder:0.01:0.12";
constexpr double kLeaf = 0.005;

PlanRequest rod_request(const std::string& metrics, std::vector<double> depths) {
  PlanRequest q;
  q.target.sources = {kRod};
  q.target.leaf = kLeaf;
  q.metrics = metrics;
  q.rolls = 3;
  q.top = 30;
  q.threads = 2;
  q.depths = std::move(depths);
  q.plugin_dirs = {GRASPMAP_PLUGIN_DIR};
  return q;
}

// The sweep of every candidate of a prepared plan at one standoff.
SweepResult sweep_at(const PreparedPlan& p, double standoff, Backend backend, bool exact) {
  SweepOptions so;
  so.rolls = 3;
  so.standoff = standoff;
  so.threads = 2;
  so.backend = backend;
  so.exact_terms = exact;
  return run_sweep(p.target.grid, p.target.surface, p.setup, p.metrics, p.candidates, so);
}

TEST(Depths, EachDepthBlockIsTheSweepAtThatStandoffAndTheBestIsKept) {
  // Not sorted, one far standoff (0.2 m: the probes hold nothing) and one
  // deeper: the blocks must follow the order given.
  const std::vector<double> depths{0.01, 0.0, 0.2, -0.005, 0.015};
  Planner planner(rod_request("1,7", depths));
  planner.prepare();
  const PreparedPlan& p = planner.prepared();
  SweepResult r = planner.sweep(p.candidates);
  const uint64_t C = r.candidates();
  ASSERT_EQ(r.depths, depths);
  ASSERT_EQ(r.terms.size(), C * depths.size());
  std::vector<SweepResult> one;
  for (double d : depths) one.push_back(sweep_at(p, d, Backend::Cpu, false));
  for (size_t d = 0; d < depths.size(); ++d)
    for (uint64_t c = 0; c < C; ++c) {
      ASSERT_TRUE(r.terms[d * C + c] == one[d].terms[c]) << "depth " << depths[d] << " candidate " << c;
      for (size_t m = 0; m < 2; ++m) ASSERT_EQ(r.scores[m][d * C + c], one[d].scores[m][c]);
    }
  const PlanResult out = std::move(planner).finish(std::move(r));
  const SweepResult& best = out.sweep;
  uint64_t far_won = 0;
  for (size_t m = 0; m < 2; ++m) {
    ASSERT_EQ(best.scores[m].size(), C);
    for (uint64_t c = 0; c < C; ++c) {
      // The first depth reaching the largest score, by a plain scan.
      size_t arg = 0;
      for (size_t d = 1; d < depths.size(); ++d)
        if (one[d].scores[m][c] > one[arg].scores[m][c]) arg = d;
      ASSERT_EQ(best.depth_of(m, c), arg) << "metric " << m << " candidate " << c;
      ASSERT_EQ(best.scores[m][c], one[arg].scores[m][c]);
      ASSERT_TRUE(best.terms_of(m, c) == one[arg].terms[c]);
      ASSERT_EQ(best.standoff_of(m, c), depths[arg]);
      far_won += arg == 2;
    }
    // The map is the best roll of the best depths; each grasp is posed at its depth.
    const MetricResult& mr = out.metrics[m];
    ASSERT_FALSE(mr.grasps.empty());
    for (const RankedGrasp& g : mr.grasps) {
      EXPECT_EQ(g.standoff, best.standoff_of(m, g.candidate));
      const Vec3 c = voxel_centre(p.target.surface.voxels[g.surface_index], p.target.leaf);
      const Vec3 n = p.target.surface.normals[g.surface_index];
      EXPECT_EQ(g.frame.o.x, c.x - g.standoff * n.x);
      EXPECT_EQ(g.frame.o.y, c.y - g.standoff * n.y);
      EXPECT_EQ(g.frame.o.z, c.z - g.standoff * n.z);
    }
  }
  // 0.2 m away nothing is in the region: its scores are 0, which never beat
  // a depth listed before it (ties go to the first).
  EXPECT_EQ(far_won, 0u);
}

TEST(Depths, TiesGoToTheFirstListedDepth) {
  // 0.3 m away every score is 0: listed first it is kept wherever the
  // surface standoff scores 0 too, and only there.
  const PlanResult out = run_plan_request(rod_request("7", {0.3, 0.0}));
  const SweepResult& r = out.sweep;
  Planner planner(rod_request("7", {}));
  planner.prepare();
  const SweepResult at0 = planner.sweep(planner.prepared().candidates);
  uint64_t zero = 0, positive = 0;
  for (uint64_t c = 0; c < r.candidates(); ++c) {
    const bool scores = at0.scores[0][c] > 0;
    EXPECT_EQ(r.depth_of(0, c), scores ? 1u : 0u) << c;
    EXPECT_EQ(r.scores[0][c], at0.scores[0][c]);
    (scores ? positive : zero) += 1;
  }
  EXPECT_GT(zero, 0u);
  EXPECT_GT(positive, 0u);
}

TEST(Depths, EveryProbeTermAtEveryDepthAgreesWithTheReferenceBackend) {
  // A short rod, every term counted (no score floor), metrics needing the
  // region, the body and the rays; a depth 0.15 m out (the grid's margin
  // grows to hold it: nothing is clipped) and one deeper.
  PlanRequest q = rod_request("1,5", {0.0, -0.01, 0.012, 0.15});
  q.target.sources = {"builtin:cylinder:0.01:0.04"};
  Planner planner(q);
  planner.prepare();
  const PreparedPlan& p = planner.prepared();
  EXPECT_GE(p.target.grid.shape().nx * p.target.leaf, 2 * 0.15);
  for (double d : q.depths) {
    const SweepResult fast = sweep_at(p, d, Backend::Cpu, true);
    const SweepResult ref = sweep_at(p, d, Backend::Reference, true);
    ASSERT_EQ(fast.candidates(), ref.candidates());
    uint64_t occupied = 0;
    for (uint64_t c = 0; c < fast.candidates(); ++c) {
      ASSERT_TRUE(fast.terms[c] == ref.terms[c]) << "depth " << d << " candidate " << c;
      occupied += fast.terms[c].region_occupied;
    }
    if (d == 0.15) {
      EXPECT_EQ(occupied, 0u);
    } else {
      EXPECT_GT(occupied, 0u) << d;
    }
  }
  // And the reference backend's own --depths sweep keeps the same bests.
  PlanRequest qr = q;
  qr.backend = PlanBackend::Reference;
  const PlanResult a = run_plan_request(q), b = run_plan_request(qr);
  for (size_t m = 0; m < 2; ++m) {
    EXPECT_EQ(a.sweep.best_depth[m], b.sweep.best_depth[m]);
    EXPECT_EQ(a.metrics[m].map.value, b.metrics[m].map.value);
  }
}

TEST(Depths, FragileZonesAreCountedOnEachDepthsOwnPoses) {
  // The rod's upper quarter is fragile; each depth's flags and zeroed
  // scores must be those of a plan at that one standoff.
  PlanRequest q = rod_request("7", {0.0, 0.012});
  add_fragile_spec(q.fragile, "box:-1,-1,0.03,1,1,1");
  const PlanResult out = run_plan_request(q);
  const uint64_t C = out.sweep.candidates();
  ASSERT_EQ(out.fragile.size(), 2 * C);
  std::vector<PlanResult> one;
  for (double d : q.depths) {
    PlanRequest single = q;
    single.depths.clear();
    single.standoff = d;
    one.push_back(run_plan_request(single));
  }
  uint64_t differ = 0;
  for (uint64_t c = 0; c < C; ++c) {
    for (size_t d = 0; d < 2; ++d) ASSERT_EQ(out.fragile[d * C + c], one[d].fragile[c]) << d << " " << c;
    differ += one[0].fragile[c] != one[1].fragile[c];
    ASSERT_EQ(out.sweep.scores[0][c], std::max(one[0].sweep.scores[0][c], one[1].sweep.scores[0][c]));
  }
  EXPECT_GT(differ, 0u);  // backing away moves the boxes: other candidates touch the zone
  ASSERT_FALSE(out.metrics[0].grasps.empty());
  for (const RankedGrasp& g : out.metrics[0].grasps) EXPECT_FALSE(out.fragile_at(0, g.candidate));
}

// ---- the command line --------------------------------------------------------

std::vector<std::string> rod_args(const std::string& out, const std::vector<std::string>& more,
                                  const std::string& metric = "7") {
  std::vector<std::string> a{"plan",  "--target",  kRod,   "--leaf",    "0.005",  "--metric", metric, "--rolls", "3",
                             "--top", "20",        "--formats", "ply,json,csv", "--plugin-dir", GRASPMAP_PLUGIN_DIR,
                             "--out", out,         "--quiet"};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

nlohmann::json grasps_of(const std::string& dir) {
  return nlohmann::json::parse(test::slurp(dir + "/grasps.json"));
}

TEST(DepthsCli, ARodNarrowerThanTheJawsScoresHigherWhenTheGripperMayBackAway) {
  test::ScratchDir d;
  const std::string base = d.str() + "/base", deep = d.str() + "/depths";
  ASSERT_EQ(test::run_cli(rod_args(base, {"--threads", "2"})).status, 0);
  const test::CliResult r = test::run_cli(rod_args(deep, {"--threads", "2", "--depths", "0,0.005,0.01,0.015"}));
  ASSERT_EQ(r.status, 0) << r.err;
  const test::Ply a = test::read_ply(base + "/map.ply"), b = test::read_ply(deep + "/map.ply");
  ASSERT_EQ(a.count, b.count);
  EXPECT_EQ(a.columns.count("best_depth"), 0u);  // a run at one standoff says nothing of depths
  ASSERT_EQ(b.columns.count("best_depth"), 1u);
  const std::set<double> listed{0, 0.005, 0.01, 0.015};
  double max_a = 0, max_b = 0;
  size_t higher = 0;
  for (size_t v = 0; v < a.count; ++v) {
    const double sa = a.columns.at("score")[v], sb = b.columns.at("score")[v];
    EXPECT_GE(sb, sa) << v;  // 0 is listed: a voxel never loses
    higher += sb > sa;
    max_a = std::max(max_a, sa), max_b = std::max(max_b, sb);
    EXPECT_EQ(listed.count(b.columns.at("best_depth")[v]), 1u);
    if (sb == sa) {
      EXPECT_EQ(b.columns.at("best_depth")[v], 0.0) << v;  // a tie keeps the first depth
    }
  }
  EXPECT_GT(higher, 0u);
  EXPECT_GT(max_b, max_a * 1.1);
  const nlohmann::json ja = grasps_of(base), jb = grasps_of(deep);
  EXPECT_FALSE(ja.contains("depths"));
  EXPECT_FALSE(ja["grasps"][0].contains("standoff"));
  EXPECT_EQ(jb["depths"], (nlohmann::json{0, 0.005, 0.01, 0.015}));
  EXPECT_GT(jb["grasps"][0]["score"].get<double>(), ja["grasps"][0]["score"].get<double>());
  bool backed_away = false;
  for (const auto& g : jb["grasps"]) {
    ASSERT_TRUE(g.contains("standoff"));
    EXPECT_EQ(listed.count(g["standoff"].get<double>()), 1u);
    backed_away = backed_away || g["standoff"].get<double>() > 0;
  }
  EXPECT_TRUE(backed_away);
  const std::string csv = test::slurp(deep + "/grasps.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')).substr(csv.find('\n') - 9), ",standoff");
  EXPECT_EQ(test::slurp(base + "/grasps.csv").find("standoff"), std::string::npos);
}

TEST(DepthsCli, OneDepthIsTheStandoffAndThreadCountsGiveTheSameBits) {
  test::ScratchDir d;
  const std::string s = d.str() + "/standoff", one = d.str() + "/one", t1 = d.str() + "/t1", t2 = d.str() + "/t2";
  ASSERT_EQ(test::run_cli(rod_args(s, {"--standoff", "0.01"})).status, 0);
  ASSERT_EQ(test::run_cli(rod_args(one, {"--depths", "0.01"})).status, 0);
  const test::Ply ps = test::read_ply(s + "/map.ply"), po = test::read_ply(one + "/map.ply");
  for (const char* col : {"score", "score_r0", "score_r1", "score_r2"}) EXPECT_EQ(ps.columns.at(col), po.columns.at(col));
  for (double x : po.columns.at("best_depth")) EXPECT_EQ(x, 0.01);
  const std::vector<std::string> many{"--depths", "0.015,-0.005,0,0.01"};
  std::vector<std::string> a1 = rod_args(t1, many, "1,7"), a2 = rod_args(t2, many, "1,7");
  a1.insert(a1.end(), {"--threads", "1"});
  a2.insert(a2.end(), {"--threads", "2"});
  ASSERT_EQ(test::run_cli(a1).status, 0);
  ASSERT_EQ(test::run_cli(a2).status, 0);
  for (const char* m : {"superimposition", "superimposition+coplanarity"}) {
    const std::string ply = test::slurp(t1 + "/" + m + "/map.ply");
    ASSERT_GT(ply.size(), 1000u);
    EXPECT_TRUE(ply == test::slurp(t2 + "/" + m + "/map.ply")) << m;
    nlohmann::json j1 = grasps_of(t1 + "/" + m), j2 = grasps_of(t2 + "/" + m);
    for (nlohmann::json* j : {&j1, &j2})
      for (const char* key : {"engine", "run", "seconds"}) j->erase(key);
    EXPECT_EQ(j1, j2) << m;
  }
}

TEST(DepthsCli, TheEmulatedCudaBackendWritesTheCpuMaps) {
  test::ScratchDir d;
  const std::vector<std::string> more{"--depths", "0,0.01,-0.005"};
  std::vector<std::string> cuda = rod_args(d.str() + "/cuda", more, "1");
  cuda.insert(cuda.end(), {"--backend", "cuda"});
  ASSERT_EQ(test::run_cli(rod_args(d.str() + "/cpu", more, "1")).status, 0);
  const test::CliResult r = test::run_cli(cuda, "GRASPMAP_CUDA_EMULATE=1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(test::slurp(d.str() + "/cpu/map.ply") == test::slurp(d.str() + "/cuda/map.ply"));
}

TEST(DepthsCli, BadDepthsAreRefusedInOneLine) {
  test::ScratchDir d;
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases{
      {{"--depths", ""}, "--depths '': item 1 is empty"},
      {{"--depths", "0,,-0.02"}, "--depths '0,,-0.02': item 2 is empty"},
      {{"--depths", "0,nan"}, "--depths '0,nan': item 2 'nan' is not a finite number of metres"},
      {{"--depths", "0,0.01m"}, "item 2 '0.01m' is not a finite number of metres"},
      {{"--depths", "0,-0.02,0"}, "--depths '0,-0.02,0': 0 is listed twice (items 1 and 3)"},
      {{"--depths", "0,0.01", "--standoff", "0.01"}, "--standoff and --depths both given"},
  };
  for (const Case& c : cases) {
    const test::CliResult r = test::run_cli(rod_args(d.str() + "/bad", c.args));
    EXPECT_EQ(r.status, 1) << c.says;
    EXPECT_EQ(r.err.rfind("graspmap: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d.str() + "/bad/map.ply")) << c.says;
  }
  std::string many = "0";
  for (int i = 1; i <= 255; ++i) many += "," + std::to_string(i) + "e-4";
  const test::CliResult r = test::run_cli(rod_args(d.str() + "/bad", {"--depths", many}));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("256 depths are listed, at most 255 may be"), std::string::npos) << r.err;
  const test::CliResult sim = test::run_cli({"simulate", "--target", kRod, "--leaf", "0.005", "--depths", "0,0.01",
                                             "--plugin-dir", GRASPMAP_PLUGIN_DIR, "--out", d.str() + "/sim"});
  EXPECT_EQ(sim.status, 1);
  EXPECT_EQ(std::count(sim.err.begin(), sim.err.end(), '\n'), 1) << sim.err;
  if (sim.err.find("without MuJoCo") == std::string::npos) {
    EXPECT_NE(sim.err.find("--depths is for plan and local"), std::string::npos) << sim.err;
  }
}

// What is kept for one standoff only is refused with --depths, in one line
// and before anything is written: the corridor, a metric's own terms; and
// route refuses a map planned with --depths.
TEST(DepthsCli, WhatIsKeptAtOneStandoffIsRefusedWithDepths) {
  test::ScratchDir d;
  const std::string out = d.str() + "/bad";
  struct Case {
    std::vector<std::string> args;
    std::string says;
    std::string metric;
  };
  std::vector<Case> cases{
      {{"--depths", "0,0.01", "--approach-clearance", "0.05"}, "--approach-clearance and --depths both given", "7"},
  };
  if (std::filesystem::exists(std::string(GRASPMAP_PLUGIN_DIR) + "/gm_metrics_wrench.so"))
    cases.push_back({{"--depths", "0,0.01"}, "--depths with metric wrench: its own terms are kept at one standoff", "8"});
  for (const Case& c : cases) {
    const test::CliResult r = test::run_cli(rod_args(out, c.args, c.metric));
    EXPECT_EQ(r.status, 1) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out + "/map.ply")) << c.says;
  }
  const std::string run = d.str() + "/run";
  ASSERT_EQ(test::run_cli(rod_args(run, {"--depths", "0,0.005"})).status, 0);
  const test::CliResult r = test::run_cli({"route", "--from", run, "--start", "0", "0", "0.1", "--goal", "0", "0", "-0.1",
                                           "--out", d.str() + "/route"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("was planned with --depths 0,0.005: a route needs the map of a plan at one standoff"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d.str() + "/route/route.json"));
}

}  // namespace
}  // namespace graspmap
