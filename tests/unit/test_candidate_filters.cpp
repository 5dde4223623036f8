// --approach-cone and --reach (graspmap/plan/candidate_filters.hpp): the
// kept candidates and the counts against a brute-force filter over every
// candidate of an unfiltered run, with a tilted cone, an off-centre sphere
// and a standoff (the reach test is on the candidate origin, not the voxel).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspmap/plan/plan.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"

namespace graspmap {
namespace {

const Vec3 kAxis{0.3, -1, 0.5};
constexpr double kDeg = 50, kStandoff = 0.01, kRadius = 0.05;
const Vec3 kCentre{0.02, -0.01, 0.03};

PlanRequest box_request() {
  PlanRequest q;
  q.target.sources = {"builtin:box:0.08x0.06x0.05"};
  q.target.leaf = 0.005;
  q.rolls = 3;
  q.standoff = kStandoff;
  q.threads = 2;
  q.plugin_dirs = {GRASPMAP_PLUGIN_DIR};
  return q;
}

// Whether normal n lies within kDeg of kAxis, by the cosine; -1 when it is
// within 1e-9 of the cone's edge (left out of the comparison).
int in_cone(const Vec3& n) {
  const double c = (n.x * kAxis.x + n.y * kAxis.y + n.z * kAxis.z) /
                   std::sqrt(kAxis.x * kAxis.x + kAxis.y * kAxis.y + kAxis.z * kAxis.z);
  const double edge = std::cos(kDeg * M_PI / 180);
  return std::fabs(c - edge) < 1e-9 ? -1 : c >= edge;
}

int in_reach(const Vec3& centre, const Vec3& n) {
  const double dx = centre.x - kStandoff * n.x - kCentre.x, dy = centre.y - kStandoff * n.y - kCentre.y,
               dz = centre.z - kStandoff * n.z - kCentre.z;
  const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  return std::fabs(d - kRadius) < 1e-9 ? -1 : d <= kRadius;
}

TEST(CandidateFilters, KeptVoxelsAndCountsMatchABruteForce) {
  Planner all(box_request());
  all.prepare();
  const PreparedPlan& p = all.prepared();
  PlanRequest q = box_request();
  q.filters.cone = ApproachCone{kAxis, kDeg};
  q.filters.reach = ReachSphere{kCentre, kRadius};
  Planner filtered(q);
  filtered.prepare();
  const PreparedPlan& f = filtered.prepared();
  std::vector<uint32_t> kept;
  uint64_t cone = 0, reach = 0, either = 0;
  for (uint32_t si : p.candidates) {
    const Vec3& n = p.target.surface.normals[si];
    const int c = in_cone(n), r = in_reach(voxel_centre(p.target.surface.voxels[si], p.target.leaf), n);
    ASSERT_GE(c, 0) << "a voxel on the cone's edge";
    ASSERT_GE(r, 0) << "a voxel on the sphere";
    cone += c ? 0 : 3, reach += r ? 0 : 3, either += c && r ? 0 : 3;
    if (c && r) kept.push_back(si);
  }
  EXPECT_EQ(f.candidates, kept);
  EXPECT_EQ(f.filtered.cone, cone);
  EXPECT_EQ(f.filtered.reach, reach);
  EXPECT_EQ(f.filtered.either, either);
  // Neither filter is trivial here, and they overlap without one holding the other.
  EXPECT_GT(cone, 0u);
  EXPECT_GT(reach, 0u);
  EXPECT_LT(either, cone + reach);
  EXPECT_GT(kept.size(), 0u);
}

// grasps.json counts what each filter removed; map.ply holds every voxel of
// the unfiltered map in the same order, the removed ones with `filtered` set
// to the filters that removed them and every score NaN, the kept ones scored.
TEST(CandidateFilters, GraspsJsonCountsThemAndTheMapMarksTheFilteredVoxels) {
  test::ScratchDir out;
  std::vector<std::string> args{"plan", "--target", "builtin:box:0.08x0.06x0.05", "--leaf", "0.005", "--rolls", "3",
                                "--standoff", "0.01", "--formats", "ply,json", "--quiet"};
  std::vector<std::string> on = args;
  on.insert(on.end(), {"--approach-cone", "0.3", "-1", "0.5", "50", "--reach", "0.02", "-0.01", "0.03", "0.05",
                       "--out", out.str() + "/on"});
  args.insert(args.end(), {"--out", out.str() + "/off"});
  ASSERT_EQ(test::run_cli(args).status, 0);
  const test::CliResult r = test::run_cli(on);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto off = nlohmann::json::parse(test::slurp(out.str() + "/off/grasps.json"));
  const auto doc = nlohmann::json::parse(test::slurp(out.str() + "/on/grasps.json"));
  EXPECT_FALSE(off.contains("candidate_filters"));
  const auto& cf = doc["candidate_filters"];
  const test::Ply all = test::read_ply(out.str() + "/off/map.ply");
  const test::Ply map = test::read_ply(out.str() + "/on/map.ply");
  EXPECT_EQ(all.columns.count("filtered"), 0u);
  ASSERT_EQ(map.count, all.count);
  ASSERT_EQ(map.columns.count("filtered"), 1u);
  uint64_t cone = 0, reach = 0, either = 0, kept = 0;
  for (size_t v = 0; v < all.count; ++v) {
    for (const char* a : {"x", "y", "z", "nx", "ny", "nz"}) ASSERT_EQ(map.columns.at(a)[v], all.columns.at(a)[v]) << v;
    const Vec3 n{all.columns.at("nx")[v], all.columns.at("ny")[v], all.columns.at("nz")[v]};
    // The PLY's float centres, rounded back onto the lattice.
    const Vec3 c{(std::floor(all.columns.at("x")[v] / 0.005) + 0.5) * 0.005,
                 (std::floor(all.columns.at("y")[v] / 0.005) + 0.5) * 0.005,
                 (std::floor(all.columns.at("z")[v] / 0.005) + 0.5) * 0.005};
    const bool a = in_cone(n) == 1, b = in_reach(c, n) == 1;
    cone += a ? 0 : 3, reach += b ? 0 : 3, either += a && b ? 0 : 3;
    EXPECT_EQ(map.columns.at("filtered")[v], (a ? 0 : 1) + (b ? 0 : 2)) << v;
    const bool scored = a && b;
    kept += scored;
    for (const char* s : {"score", "score_r0", "score_r1", "score_r2"})
      EXPECT_EQ(std::isnan(map.columns.at(s)[v]), !scored) << v << " " << s;
  }
  EXPECT_GT(kept, 0u);
  EXPECT_LT(kept, all.count);
  EXPECT_EQ(cf["approach_cone"]["candidates_filtered"], cone);
  EXPECT_EQ(cf["approach_cone"]["degrees"], 50.0);
  EXPECT_EQ(cf["reach"]["candidates_filtered"], reach);
  EXPECT_EQ(cf["reach"]["radius"], 0.05);
  EXPECT_EQ(cf["candidates_filtered"], either);
  EXPECT_EQ(doc["candidates_evaluated"].get<uint64_t>() + either, off["candidates_evaluated"].get<uint64_t>());
  EXPECT_EQ(kept * 3 + either, all.count * 3);
}

TEST(CandidateFilters, RefusesAnEmptyResultAndABadConeInOneLine) {
  test::ScratchDir out;
  const test::CliResult none = test::run_cli({"plan", "--target", "builtin:box", "--reach", "5", "5", "5", "0.1",
                                              "--quiet", "--out", out.str() + "/a"});
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.err.find("--approach-cone and --reach leave no candidate"), std::string::npos) << none.err;
  EXPECT_EQ(test::count_lines(none.err), 1u);
  const test::CliResult zero = test::run_cli({"plan", "--target", "builtin:box", "--approach-cone", "0", "0", "0",
                                              "30", "--quiet", "--out", out.str() + "/b"});
  EXPECT_EQ(zero.status, 1);
  EXPECT_NE(zero.err.find("--approach-cone needs a direction"), std::string::npos) << zero.err;
  EXPECT_FALSE(std::filesystem::exists(out.str() + "/a/grasps.json"));
  EXPECT_FALSE(std::filesystem::exists(out.str() + "/b/grasps.json"));
}

}  // namespace
}  // namespace graspmap
