// The plan facade (graspmap/plan/plan.hpp) called as a library: invariants a
// wrong wiring would break (the W/2 suppression default, the region of
// interest, the rolls, the default leaf rule with the gripper shaped at that
// leaf), and the facade's result against the command's grasps.json for the
// same request.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspmap/plan/plan.hpp"
#include "graspmap/plan/plan_refused.hpp"
#include "run_cli.hpp"

namespace graspmap {
namespace {

// A box target with parameters away from every default.
PlanRequest box_request() {
  PlanRequest q;
  q.target.sources = {"builtin:box:0.3x0.2x0.1"};
  q.target.leaf = 0.008;
  q.gripper = "simple";
  q.metrics = "1";
  q.rolls = 3;
  q.top = 25;
  q.threads = 2;
  q.roi = Box{{-0.02, -0.2, -0.2}, {0.2, 0.2, 0.2}};
  q.plugin_dirs = {GRASPMAP_PLUGIN_DIR};
  q.output_folder = "/tmp";
  return q;
}

TEST(PlanFacade, GraspsKeepTheDefaultDistanceInsideTheRegionOfInterest) {
  const PlanRequest q = box_request();
  const PlanResult r = run_plan_request(q);
  const PreparedPlan& p = *r.prepared;
  EXPECT_EQ(p.target.leaf, 0.008);
  EXPECT_EQ(p.nms_radius, p.gripper.width / 2);
  // The candidates: exactly the surface voxels whose centre is inside the roi.
  std::vector<uint32_t> inside;
  for (uint32_t i = 0; i < p.target.surface.voxels.size(); ++i) {
    const Vec3 c = voxel_centre(p.target.surface.voxels[i], p.target.leaf);
    if (c.x >= q.roi->lo.x && c.x <= q.roi->hi.x && c.y >= q.roi->lo.y && c.y <= q.roi->hi.y &&
        c.z >= q.roi->lo.z && c.z <= q.roi->hi.z)
      inside.push_back(i);
  }
  ASSERT_FALSE(inside.empty());
  ASSERT_LT(inside.size(), p.target.surface.voxels.size());  // the roi cut something
  EXPECT_EQ(p.candidates, inside);
  EXPECT_EQ(r.sweep.voxels, inside);
  EXPECT_EQ(r.sweep.rolls, 3u);
  ASSERT_EQ(r.sweep.scores.size(), 1u);
  EXPECT_EQ(r.sweep.scores[0].size(), inside.size() * 3);
  ASSERT_EQ(r.metrics.size(), 1u);
  EXPECT_EQ(r.metrics[0].map.value.size(), inside.size());
  const std::vector<RankedGrasp>& g = r.metrics[0].grasps;
  ASSERT_GT(g.size(), 2u);
  EXPECT_LE(g.size(), 25u);
  for (size_t a = 0; a < g.size(); ++a) {
    EXPECT_EQ(g[a].rank, a + 1);
    EXPECT_GT(g[a].score, 0);
    EXPECT_LT(g[a].roll, 3u);
    if (a > 0) {
      EXPECT_GE(g[a - 1].score, g[a].score);
    }
    // Every kept grasp lies farther than W/2 from every other.
    for (size_t b = 0; b < a; ++b) {
      EXPECT_GT(norm(g[a].frame.o - g[b].frame.o), p.gripper.width / 2);
    }
  }
}

TEST(PlanFacade, RefusalsAreTypedAndNameNoFlag) {
  PlanRequest q = box_request();
  q.roi = Box{{5, 5, 5}, {6, 6, 6}};
  try {
    run_plan_request(q);
    FAIL() << "an roi without a surface voxel was accepted";
  } catch (const PlanRefused& e) {
    EXPECT_EQ(e.reason(), PlanRefused::Reason::NoSurfaceVoxelInRoi);
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
  }
  q = box_request();
  q.target.voxels = 10;  // and a leaf
  try {
    run_plan_request(q);
    FAIL() << "a leaf and a voxel count were accepted together";
  } catch (const PlanRefused& e) {
    EXPECT_EQ(e.reason(), PlanRefused::Reason::LeafAndVoxelCount);
  }
}

// Records what the facade reports while it prepares.
struct Notes : PlanObserver {
  std::string leaf_why;
  bool layout = false;
  void default_leaf_chosen(const std::string& why) override { leaf_why = why; }
  void layout_planned(const LayoutPlan&) override { layout = true; }
};

TEST(PlanFacade, AMeshGetsTheDefaultLeafAndTheGripperShapedAtIt) {
  test::ScratchDir d;
  const std::string obj = d.write("cube.obj",
                                  "v 0.01 0.01 0.01\nv 0.09 0.01 0.01\nv 0.09 0.09 0.01\nv 0.01 0.09 0.01\n"
                                  "v 0.01 0.01 0.09\nv 0.09 0.01 0.09\nv 0.09 0.09 0.09\nv 0.01 0.09 0.09\n"
                                  "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                                  "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n");
  PlanRequest q;
  q.target.sources = {obj};
  q.gripper = "yumi";  // W/8 = 6.25 mm wins over D/2 = 15 mm and T/2 = 10 mm
  q.score = false;
  q.plugin_dirs = {GRASPMAP_PLUGIN_DIR};
  Notes notes;
  PlanHooks hooks;
  hooks.observer = &notes;
  Planner planner(q, hooks);
  planner.prepare();
  const PreparedPlan& p = planner.prepared();
  EXPECT_EQ(p.target.reader, "mesh");
  EXPECT_EQ(p.target.leaf, 0.050 / 8);
  EXPECT_NE(notes.leaf_why.find("W/8"), std::string::npos) << notes.leaf_why;
  EXPECT_TRUE(notes.layout);
  // yumi's palm is one voxel deep: of the real leaf, not of a placeholder.
  ASSERT_EQ(p.gripper.body.size(), 3u);
  EXPECT_EQ(p.gripper.body[2].lo.y, -p.target.leaf);
  EXPECT_GT(p.target.surface.voxels.size(), 0u);
}

TEST(PlanFacade, ResultIsTheCommandsGraspsJson) {
  PlanRequest q = box_request();
  q.standoff = 0.002;
  q.nms_radius = 0.03;
  const PlanResult r = run_plan_request(q);
  test::ScratchDir d;
  const test::CliResult cli =
      test::run_cli({"plan", "--target", "builtin:box:0.3x0.2x0.1", "--leaf", "0.008", "--gripper", "simple",
                     "--metric", "1", "--rolls", "3", "--top", "25", "--threads", "2", "--roi", "-0.02", "-0.2",
                     "-0.2", "0.2", "0.2", "0.2", "--standoff", "0.002", "--nms-radius", "0.03", "--formats", "json",
                     "--plugin-dir", GRASPMAP_PLUGIN_DIR, "--out", d.str(), "--quiet"});
  ASSERT_EQ(cli.status, 0) << cli.err;
  const nlohmann::json doc = nlohmann::json::parse(test::slurp(d.str() + "/grasps.json"));
  const nlohmann::json& grasps = doc.at("grasps");
  const std::vector<RankedGrasp>& g = r.metrics.at(0).grasps;
  ASSERT_EQ(grasps.size(), g.size());
  ASSERT_GT(g.size(), 0u);
  const PreparedPlan& p = *r.prepared;
  for (size_t a = 0; a < g.size(); ++a) {
    const nlohmann::json& j = grasps[a];
    EXPECT_EQ(j.at("rank").get<uint32_t>(), g[a].rank);
    EXPECT_EQ(j.at("score").get<double>(), g[a].score);
    EXPECT_EQ(j.at("roll_index").get<uint32_t>(), g[a].roll);
    const Index3 v = p.target.surface.voxels[g[a].surface_index];
    EXPECT_EQ(j.at("voxel"), (nlohmann::json{v.i, v.j, v.k})) << j.dump();
    EXPECT_EQ(j.at("position").at(0).get<double>(), g[a].frame.o.x);
  }
}

}  // namespace
}  // namespace graspmap
