// The approach corridor (--approach-clearance, graspmap/corridor.hpp),
// checked on a box at the bottom of a closed well (built here, written as a
// .bt) against an independent count: every occupied voxel of the target
// tested against the swept boxes in the gripper frame by plain arithmetic.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspmap/io/octree_write.hpp"
#include "graspmap/plan/plan.hpp"
#include "graspmap/pose.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"

namespace graspmap {
namespace {

constexpr double kLeaf = 0.005;

// A floor, a box of 8 x 8 x 10 voxels on it (x, y in [-0.02, 0.02), z in
// [0, 0.05)), walls far from it and a lid from z = 0.10 to 0.12 with a hole
// of 4 x 4 voxels over the box's centre: the jaws fit around the box, but
// nothing wider than the hole can come down to it from above.
std::vector<Index3> well_voxels() {
  std::vector<Index3> v;
  for (int32_t k = -10; k <= 23; ++k)
    for (int32_t j = -30; j <= 29; ++j)
      for (int32_t i = -30; i <= 29; ++i) {
        const bool floor = k < 0;
        const bool box = k <= 9 && i >= -4 && i <= 3 && j >= -4 && j <= 3;
        const bool wall = k < 20 && (i <= -27 || i >= 26 || j <= -27 || j >= 26);
        const bool lid = k >= 20 && !(i >= -2 && i <= 1 && j >= -2 && j <= 1);
        if (floor || box || wall || lid) v.push_back({i, j, k});
      }
  return v;
}

struct Well {
  test::ScratchDir dir;
  std::string path = dir.str() + "/well.bt";
  Well() { io::write_binary_octree(path, kLeaf, well_voxels()); }
};

// The box's top face (its surface voxels at z = 0.0475).
const Box kTopFace{{-0.02, -0.02, 0.045}, {0.02, 0.02, 0.05}};

PlanRequest well_request(const std::string& path, double clearance) {
  PlanRequest q;
  q.target.sources = {path};
  q.gripper = "simple";
  q.metrics = "7";
  q.rolls = 4;
  q.top = 100;
  q.threads = 2;
  q.roi = kTopFace;
  q.approach_clearance = clearance;
  q.plugin_dirs = {GRASPMAP_PLUGIN_DIR};
  return q;
}

bool inside(const Box& b, const Vec3& p, double eps) {
  return p.x >= b.lo.x - eps && p.x <= b.hi.x + eps && p.y >= b.lo.y - eps && p.y <= b.hi.y + eps &&
         p.z >= b.lo.z - eps && p.z <= b.hi.z + eps;
}

// Occupied voxels in a body box moved back along -y by up to L, in no
// posed body box and not in the region: from the voxel list, in the frame.
uint32_t corridor_by_hand(const Gripper& g, double L, const Frame& f, const std::vector<Index3>& occupied) {
  const double eps = 1e-6 * kLeaf;
  uint32_t n = 0;
  for (const Index3& v : occupied) {
    const Vec3 d = voxel_centre(v, kLeaf) - f.o;
    const Vec3 p{dot(d, f.x), dot(d, f.y), dot(d, f.z)};
    bool swept = false, posed = inside(g.region(), p, eps);
    for (const Box& b : g.body) {
      posed = posed || inside(b, p, eps);
      swept = swept || inside({{b.lo.x, b.lo.y - L, b.lo.z}, b.hi}, p, eps);
    }
    n += swept && !posed;
  }
  return n;
}

TEST(ApproachCorridor, BoxInAWellScoresWithoutTheCorridorAndZeroWithIt) {
  Well w;
  const PlanResult open = run_plan_request(well_request(w.path, 0));
  const PlanResult shorter = run_plan_request(well_request(w.path, 0.03));  // stops below the lid
  const PlanResult through = run_plan_request(well_request(w.path, 0.08));  // reaches through it
  const std::vector<double>& s0 = open.sweep.scores[0];
  ASSERT_EQ(s0.size(), 64u * 4);
  double best = 0;
  for (double s : s0) best = std::max(best, s);
  EXPECT_GT(best, 0.5);
  EXPECT_TRUE(open.corridor.empty());
  // Away from the box's edges (normals within 2.6 degrees of -z) the short
  // corridor meets nothing. At an edge the approach leans over the box, and
  // backing out drags the far jaw through the box's own top layer.
  const PreparedPlan& p = *through.prepared;
  ASSERT_EQ(shorter.corridor.size(), s0.size());
  size_t flat = 0;
  for (size_t c = 0; c < s0.size(); ++c) {
    if (!(p.target.surface.normals[shorter.sweep.voxels[c / 4]].z <= -0.999)) continue;
    ++flat;
    EXPECT_EQ(shorter.corridor[c], 0u) << c;
    EXPECT_EQ(shorter.sweep.scores[0][c], s0[c]) << c;
  }
  EXPECT_GE(flat, 4u * 4);
  ASSERT_EQ(through.corridor.size(), s0.size());
  for (size_t c = 0; c < s0.size(); ++c) {
    EXPECT_GT(through.corridor[c], 0u) << c;
    EXPECT_EQ(through.sweep.scores[0][c], 0.0) << c;
  }
  EXPECT_TRUE(through.metrics[0].grasps.empty());
  // Voxel (0, 0, 9) at roll 0, normal within about a degree of -z: the palm
  // swept to z = 0.1325 covers the lid's 4 layers over 19 or 20 centres
  // along its closing axis and 3 or 4 across (the tilt moves its faces
  // across centres), less the hole's 4 x 4: from 4 x 15 x 3 to 4 x 20 x 4.
  for (size_t v = 0; v < through.sweep.voxels.size(); ++v) {
    const uint32_t si = through.sweep.voxels[v];
    if (!(p.target.surface.voxels[si] == Index3{0, 0, 9})) continue;
    ASSERT_LT(p.target.surface.normals[si].z, -0.9998);
    EXPECT_GE(through.corridor[v * 4], 180u);
    EXPECT_LE(through.corridor[v * 4], 320u);
  }
}

TEST(ApproachCorridor, SpansReferenceAndBothLayoutsMatchAHandCount) {
  Well w;
  const double L = 0.061;  // the palm swept to z = 0.1135: two of the lid's four layers
  PlanRequest q = well_request(w.path, L);
  q.layout = GridLayout::Dense;
  const PlanResult dense = run_plan_request(q);
  q.layout = GridLayout::Sparse;
  const PlanResult sparse = run_plan_request(q);
  q.layout = GridLayout::Auto;
  q.backend = PlanBackend::Reference;
  q.threads = 3;
  const PlanResult reference = run_plan_request(q);
  EXPECT_EQ(dense.corridor, sparse.corridor);
  EXPECT_EQ(dense.corridor, reference.corridor);
  const std::vector<Index3> occupied = well_voxels();
  const PreparedPlan& p = *dense.prepared;
  size_t blocked = 0;
  for (size_t v = 0; v < dense.sweep.voxels.size(); ++v) {
    const uint32_t si = dense.sweep.voxels[v];
    const Vec3 c = voxel_centre(p.target.surface.voxels[si], kLeaf);
    for (uint32_t k = 0; k < 4; ++k) {
      const Frame f = candidate_frame(c, p.target.surface.normals[si], 0, k, 4);
      EXPECT_EQ(dense.corridor[v * 4 + k], corridor_by_hand(p.gripper, L, f, occupied)) << v << " roll " << k;
      blocked += dense.corridor[v * 4 + k] > 0;
    }
  }
  EXPECT_GT(blocked, 0u);
}

TEST(ApproachCorridor, ABoxInOpenSpaceScoresTheSame) {
  PlanRequest q;
  q.target.sources = {"builtin:box:0.08x0.06x0.05"};
  q.target.leaf = kLeaf;
  q.metrics = "1,5,7";
  q.rolls = 6;
  q.standoff = 0.004;
  q.threads = 2;
  q.plugin_dirs = {GRASPMAP_PLUGIN_DIR};
  const PlanResult without = run_plan_request(q);
  q.approach_clearance = 0.2;
  const PlanResult with = run_plan_request(q);
  ASSERT_EQ(with.sweep.scores.size(), 3u);
  for (size_t m = 0; m < 3; ++m) EXPECT_EQ(with.sweep.scores[m], without.sweep.scores[m]) << m;
  for (size_t c = 0; c < with.corridor.size(); ++c)
    if (without.sweep.scores[2][c] > 0) {
      EXPECT_EQ(with.corridor[c], 0u) << c;
    }
}

TEST(ApproachCorridor, GraspsJsonCountsFailuresAndHoldsTheTermOnlyWhenOn) {
  Well w;
  test::ScratchDir out;
  const std::string roi[] = {"-0.01", "-0.01", "0.045", "0.01", "0.01", "0.05"};  // the flat middle
  std::vector<std::string> args{"plan", "--target", w.path, "--gripper", "simple", "--formats", "json", "--quiet",
                                "--roi"};
  args.insert(args.end(), roi, roi + 6);
  std::vector<std::string> on = args;
  on.insert(on.end(), {"--approach-clearance", "0.03", "--out", out.str() + "/on"});
  args.insert(args.end(), {"--out", out.str() + "/off"});
  ASSERT_EQ(test::run_cli(args).status, 0);
  const test::CliResult r = test::run_cli(on);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto off_doc = nlohmann::json::parse(test::slurp(out.str() + "/off/grasps.json"));
  const auto on_doc = nlohmann::json::parse(test::slurp(out.str() + "/on/grasps.json"));
  EXPECT_FALSE(off_doc.contains("approach_corridor"));
  ASSERT_FALSE(off_doc["grasps"].empty());
  EXPECT_FALSE(off_doc["grasps"][0]["terms"].contains("corridor_collisions"));
  EXPECT_EQ(on_doc.at("approach_corridor").at("clearance"), 0.03);
  EXPECT_EQ(on_doc.at("approach_corridor").at("candidates_failed"), 0);
  ASSERT_EQ(on_doc.at("grasps").size(), off_doc.at("grasps").size());
  for (const auto& g : on_doc.at("grasps")) EXPECT_EQ(g.at("terms").at("corridor_collisions"), 0);
  // Through the lid every candidate fails: counted, none is a best grasp.
  on[on.size() - 3] = "0.08";
  on.back() = out.str() + "/through";
  ASSERT_EQ(test::run_cli(on).status, 0);
  const auto through = nlohmann::json::parse(test::slurp(out.str() + "/through/grasps.json"));
  EXPECT_EQ(through.at("approach_corridor").at("candidates_failed"), through.at("candidates_evaluated"));
  EXPECT_TRUE(through.at("grasps").empty());
}

// map.ply's corridor_rK: per vertex and roll, 1 exactly where the hand count
// of that candidate's corridor is above 0 (and then its score is 0); a run
// without the option writes no such property.
TEST(ApproachCorridor, MapPlyFlagsEachRollWhoseCorridorFailed) {
  Well w;
  test::ScratchDir out;
  const double L = 0.061;
  std::vector<std::string> args{"plan",  "--target", w.path, "--gripper", "simple", "--rolls", "4",
                                "--formats", "ply", "--quiet", "--roi", "-0.02", "-0.02", "0.045", "0.02", "0.02",
                                "0.05"};
  std::vector<std::string> on = args;
  on.insert(on.end(), {"--approach-clearance", "0.061", "--out", out.str() + "/on"});
  args.insert(args.end(), {"--out", out.str() + "/off"});
  ASSERT_EQ(test::run_cli(args).status, 0);
  const test::CliResult r = test::run_cli(on);
  ASSERT_EQ(r.status, 0) << r.err;
  const test::Ply off = test::read_ply(out.str() + "/off/map.ply");
  EXPECT_EQ(off.columns.count("corridor_r0"), 0u);
  const test::Ply ply = test::read_ply(out.str() + "/on/map.ply");
  ASSERT_EQ(ply.count, 64u);
  ASSERT_EQ(ply.columns.count("corridor_r4"), 0u);
  const std::vector<Index3> occupied = well_voxels();
  Gripper g;
  ASSERT_NO_THROW(g = gripper_preset("simple", kLeaf));
  size_t failed = 0, free = 0;
  for (size_t v = 0; v < ply.count; ++v) {
    const auto at = [&](const char* name) { return ply.columns.at(name)[v]; };
    const Vec3 c{(std::floor(at("x") / kLeaf) + 0.5) * kLeaf, (std::floor(at("y") / kLeaf) + 0.5) * kLeaf,
                 (std::floor(at("z") / kLeaf) + 0.5) * kLeaf};
    for (uint32_t k = 0; k < 4; ++k) {
      const Frame f = candidate_frame(c, {at("nx"), at("ny"), at("nz")}, 0, k, 4);
      const bool blocked = corridor_by_hand(g, L, f, occupied) > 0;
      const std::string roll = std::to_string(k);
      EXPECT_EQ(ply.columns.at("corridor_r" + roll)[v], blocked ? 1.0 : 0.0) << v << " roll " << k;
      if (blocked) {
        EXPECT_EQ(ply.columns.at("score_r" + roll)[v], 0.0) << v << " roll " << k;
      }
      failed += blocked, free += !blocked;
    }
  }
  EXPECT_GT(failed, 0u);
  EXPECT_GT(free, 0u);
}

}  // namespace
}  // namespace graspmap
