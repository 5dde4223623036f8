// Re-grasp routes (graspmap/plan/route.hpp, `graspmap route`): a straight
// bar of grasps whose suppressed spacing, hence the step count, is known;
// a bar with a hole whose width is the gap the refusal must name; every
// step within [step_min, step_max]; and a route over a real plan's map.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspmap/io/map_ply.hpp"
#include "graspmap/plan/route.hpp"
#include "run_cli.hpp"

namespace graspmap {
namespace {

constexpr double kLeaf = 0.01, kNms = 0.045;

// Voxels i = 0..99 along x (centres 0.005 .. 0.995), normal -z, one roll
// scoring 0.5, except those whose centre lies in [hole_lo, hole_hi] (0).
// Suppression within 0.045 in voxel order keeps every fifth voxel: 20
// grasps 0.05 apart, at x = 0.005 + 0.05 n.
RouteMap bar(double hole_lo = 2, double hole_hi = 2) {
  RouteMap m;
  m.leaf = kLeaf;
  m.rolls = 1;
  m.nms_radius = kNms;
  for (int32_t i = 0; i < 100; ++i) {
    m.voxels.push_back({i, 0, 0});
    m.normals.push_back({0, 0, -1});
    const double x = (i + 0.5) * kLeaf;
    m.roll_scores.push_back(x >= hole_lo && x <= hole_hi ? 0.0 : 0.5);
  }
  return m;
}

std::string write_bar(const test::ScratchDir& dir, const RouteMap& m) {
  io::MapPlyData d;
  d.leaf = m.leaf;
  d.rolls = m.rolls;
  d.voxels = m.voxels;
  d.normals = m.normals;
  d.roll_scores = m.roll_scores;
  d.value = m.roll_scores;
  d.best_roll.assign(m.voxels.size(), 0);
  d.comments = {{"metric", "superimposition+coplanarity"}, {"metric_id", "7"}, {"resolution", "0.01"},
                {"gripper", "robotiq-2f85"}, {"gripper_width", "0.0835"}, {"gripper_depth", "0.0358"},
                {"gripper_thickness", "0.0191"}, {"rolls", "1"}, {"standoff", "0"}, {"nms_radius", "0.045"},
                {"source", "a bar"}};
  std::filesystem::create_directories(dir.path / "run");
  io::write_map_ply((dir.path / "run" / "map.ply").string(), d);
  return (dir.path / "run").string();
}

TEST(Route, StraightBarTakesTheExpectedSteps) {
  RouteRequest q;
  q.start = {-0.1, 0, 0};   // nearest grasp: x = 0.005
  q.goal = {1.2, 0, 0};     // nearest grasp: x = 0.955, 19 spacings away
  q.step_max = 0.12;        // two spacings per step at most
  const RouteResult r = plan_route(bar(), q);
  ASSERT_EQ(r.nodes.size(), 20u);
  ASSERT_EQ(r.route.size(), 11u);  // ceil(19 / 2) = 10 steps
  EXPECT_NEAR(r.nodes[r.route.front()].frame.o.x, 0.005, 1e-12);
  EXPECT_NEAR(r.nodes[r.route.back()].frame.o.x, 0.955, 1e-12);
  for (size_t s = 1; s < r.route.size(); ++s) {
    const double d = norm(r.nodes[r.route[s]].frame.o - r.nodes[r.route[s - 1]].frame.o);
    EXPECT_LE(d, q.step_max);
  }
  // One spacing per step when step_max allows only that.
  q.step_max = 0.06;
  EXPECT_EQ(plan_route(bar(), q).route.size(), 20u);
  // step_min 0.09 forbids single spacings: every step spans two, so the
  // odd 19 spacings cannot be walked; 18 can (goal at x = 0.905).
  q.step_max = 0.12, q.step_min = 0.09;
  EXPECT_TRUE(plan_route(bar(), q).route.empty());
  q.goal = {0.905, 0, 0};
  const RouteResult even = plan_route(bar(), q);
  ASSERT_EQ(even.route.size(), 10u);
  for (size_t s = 1; s < even.route.size(); ++s)
    EXPECT_NEAR(norm(even.nodes[even.route[s]].frame.o - even.nodes[even.route[s - 1]].frame.o), 0.1, 1e-12);
}

TEST(Route, TiesGoToTheLargestWeakestScore) {
  // Start S and goal G 0.3 apart; two 3-step lines between them, through A
  // (0.9, the best ranked grasp) and C (0.2) above, or B and D (0.5) below.
  // The lower line's weakest grasp is stronger: it is the route.
  RouteMap m;
  m.leaf = kLeaf;
  m.rolls = 1;
  m.nms_radius = kNms;
  const Index3 at[] = {{0, 0, 0}, {10, 5, 0}, {20, 5, 0}, {10, -5, 0}, {20, -5, 0}, {30, 0, 0}};
  const double score[] = {0.95, 0.9, 0.2, 0.5, 0.5, 0.95};
  for (int n = 0; n < 6; ++n) {
    m.voxels.push_back(at[n]);
    m.normals.push_back({0, 0, -1});
    m.roll_scores.push_back(score[n]);
  }
  RouteRequest q;
  q.start = voxel_centre(at[0], kLeaf);
  q.goal = voxel_centre(at[5], kLeaf);
  q.step_max = 0.12;
  const RouteResult r = plan_route(m, q);
  ASSERT_EQ(r.route.size(), 4u);
  std::vector<Index3> line;
  for (uint32_t n : r.route) line.push_back(m.voxels[r.nodes[n].surface_index]);
  EXPECT_EQ(line, (std::vector<Index3>{at[0], at[3], at[4], at[5]}));
  EXPECT_EQ(r.weakest_score, 0.5);
  // With C as strong as B and D, the weakest scores tie: the best ranked
  // grasp at each step back from the goal, C then A.
  m.roll_scores[2] = 0.5;
  const RouteResult t = plan_route(m, q);
  ASSERT_EQ(t.route.size(), 4u);
  EXPECT_TRUE(m.voxels[t.nodes[t.route[1]].surface_index] == at[1]);
  EXPECT_TRUE(m.voxels[t.nodes[t.route[2]].surface_index] == at[2]);
}

TEST(Route, CommandWritesTheRouteAndNamesTheGapWhenThereIsNone) {
  test::ScratchDir dir;
  const std::string run = write_bar(dir, bar());
  const std::string out = dir.str() + "/route";
  const test::CliResult ok = test::run_cli({"route", "--from", run, "--start", "-0.1", "0", "0", "--goal", "1.2", "0",
                                            "0", "--step-max", "0.12", "--step-min", "0.04", "--out", out});
  ASSERT_EQ(ok.status, 0) << ok.err;
  const auto doc = nlohmann::json::parse(test::slurp(out + "/route.json"));
  EXPECT_EQ(doc["steps"], 10);
  EXPECT_EQ(doc["grasps"].size(), 11u);
  EXPECT_EQ(doc["grasps_considered"], 20);
  ASSERT_EQ(doc["step_lengths"].size(), 10u);
  for (const auto& d : doc["step_lengths"]) {
    EXPECT_LE(d.get<double>(), 0.12 * (1 + 1e-9));
    EXPECT_GE(d.get<double>(), 0.04 * (1 - 1e-9));
  }
  EXPECT_EQ(doc["grasps"][0]["approach"], nlohmann::json::array({0.0, 0.0, -1.0}));
  EXPECT_TRUE(std::filesystem::exists(out + "/route.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/route.html"));

  // A hole over x in [0.3, 0.7]: grasps at 0.255 and 0.705 (the first kept
  // past the hole) are 0.45 apart, the largest gap on any connection.
  test::ScratchDir dir2;
  const std::string holed = write_bar(dir2, bar(0.3, 0.7));
  const std::string out2 = dir2.str() + "/route";
  const test::CliResult no = test::run_cli({"route", "--from", holed, "--start", "0", "0", "0", "--goal", "1", "0",
                                            "0", "--step-max", "0.12", "--out", out2});
  EXPECT_EQ(no.status, 1);
  EXPECT_EQ(test::count_lines(no.err), 1u) << no.err;
  EXPECT_NE(no.err.find("the largest gap to close is 0.45"), std::string::npos) << no.err;
  EXPECT_NE(no.err.find("--step-max"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out2));
  // That gap as step_max connects them.
  const test::CliResult closed = test::run_cli({"route", "--from", holed, "--start", "0", "0", "0", "--goal", "1",
                                                "0", "0", "--step-max", "0.45", "--out", out2, "--quiet"});
  EXPECT_EQ(closed.status, 0) << closed.err;
}

TEST(Route, OverARealPlansMapEveryStepIsWithinTheBounds) {
  test::ScratchDir dir;
  const std::string run = dir.str() + "/plan";
  ASSERT_EQ(test::run_cli({"plan", "--target", "builtin:box:0.6x0.04x0.04", "--leaf", "0.01", "--formats", "ply",
                           "--quiet", "--out", run})
                .status,
            0);
  const std::string out = dir.str() + "/route";
  const test::CliResult r = test::run_cli({"route", "--from", run, "--start", "-0.3", "0", "0.02", "--goal", "0.3",
                                           "0", "0.02", "--step-max", "0.1", "--step-min", "0.03", "--out", out});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(test::slurp(out + "/route.json"));
  // At least the straight distance between its ends over the longest step.
  const auto& first = doc["grasps"].front()["position"];
  const auto& last = doc["grasps"].back()["position"];
  const double span = std::hypot(last[0].get<double>() - first[0].get<double>(),
                                 last[1].get<double>() - first[1].get<double>(),
                                 last[2].get<double>() - first[2].get<double>());
  EXPECT_GT(span, 0.4);
  EXPECT_GE(doc["steps"].get<double>(), std::ceil(span / 0.1));
  for (const auto& d : doc["step_lengths"]) {  // to the steps' relative rounding of 1e-9
    EXPECT_LE(d.get<double>(), 0.1 * (1 + 1e-9));
    EXPECT_GE(d.get<double>(), 0.03 * (1 - 1e-9));
  }
  for (const auto& g : doc["grasps"]) EXPECT_GT(g["score"].get<double>(), 0);
}

TEST(Route, RefusesAFolderWithoutAMap) {
  test::ScratchDir dir;
  const test::CliResult r =
      test::run_cli({"route", "--from", dir.str(), "--start", "0", "0", "0", "--goal", "1", "0", "0"});
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("map.ply"), std::string::npos);
}

}  // namespace
}  // namespace graspmap
