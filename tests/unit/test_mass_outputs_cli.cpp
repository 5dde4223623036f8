// The target's mass properties in grasps.json and `info` (docs/cli.md, "Mass
// properties"), through the real command: a box against its closed form,
// every grasp's com_distance against a cross product.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "run_cli.hpp"

namespace {

using graspmap::test::CliResult;
using graspmap::test::run_cli;
using graspmap::test::ScratchDir;
using graspmap::test::slurp;
using nlohmann::json;

// A 0.3 x 0.2 x 0.1 m box on the 1 cm lattice: 30 x 20 x 10 voxels exactly.
const double kA = 0.3, kB = 0.2, kC = 0.1;

json planned_box(const ScratchDir& dir, const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"plan", "--target", "builtin:box:0.3x0.2x0.1", "--metric", "7", "--top", "25",
                                   "--formats", "json", "--quiet", "--out", dir.str()};
  args.insert(args.end(), extra.begin(), extra.end());
  const CliResult r = run_cli(args);
  EXPECT_EQ(r.status, 0) << r.err;
  return json::parse(slurp(dir.str() + "/grasps.json"));
}

TEST(MassOutputsCli, GraspsJsonCarriesTheBoxsClosedForm) {
  ScratchDir dir;
  const json g = planned_box(dir, {"--density", "500"});
  const json& m = g["target"]["mass_properties"];
  const double volume = kA * kB * kC, mass = 500 * volume;
  EXPECT_NEAR(m["volume"].get<double>(), volume, 1e-15);
  EXPECT_NEAR(m["mass"].get<double>(), mass, 1e-12);
  EXPECT_EQ(m["density"].get<double>(), 500.0);
  const double box_centre[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m["centre_of_mass"][a].get<double>(), box_centre[a], 1e-12);
  const double diag[3] = {mass / 12 * (kB * kB + kC * kC), mass / 12 * (kA * kA + kC * kC),
                          mass / 12 * (kA * kA + kB * kB)};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(m["inertia"][3 * r + c].get<double>(), r == c ? diag[r] : 0.0, 1e-12) << r << c;
  // Ascending: the smallest moment is about the longest side (x).
  EXPECT_NEAR(m["principal_moments"][0].get<double>(), diag[0], 1e-12);
  EXPECT_NEAR(m["principal_moments"][1].get<double>(), diag[1], 1e-12);
  EXPECT_NEAR(m["principal_moments"][2].get<double>(), diag[2], 1e-12);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m["principal_axes"][a][a].get<double>(), 1.0, 1e-12);
}

TEST(MassOutputsCli, MassGivenOutrightSetsTheDensity) {
  ScratchDir dir;
  const json g = planned_box(dir, {"--mass", "3"});
  const json& m = g["target"]["mass_properties"];
  EXPECT_EQ(m["mass"].get<double>(), 3.0);
  EXPECT_NEAR(m["density"].get<double>(), 3 / (kA * kB * kC), 1e-9);
}

TEST(MassOutputsCli, EveryGraspsComDistanceIsTheDistanceToItsClosingLine) {
  ScratchDir dir;
  const json g = planned_box(dir, {});
  const double depth = g["gripper"]["depth"].get<double>();
  const json& com = g["target"]["mass_properties"]["centre_of_mass"];
  ASSERT_FALSE(g["grasps"].empty());
  for (const json& x : g["grasps"]) {
    double d[3], c[3];
    for (int a = 0; a < 3; ++a) {
      d[a] = com[a].get<double>() - (x["position"][a].get<double>() + depth / 2 * x["approach"][a].get<double>());
      c[a] = x["closing"][a].get<double>();
    }
    const double cross[3] = {d[1] * c[2] - d[2] * c[1], d[2] * c[0] - d[0] * c[2], d[0] * c[1] - d[1] * c[0]};
    EXPECT_NEAR(x["com_distance"].get<double>(), std::sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]),
                1e-12);
  }
}

TEST(MassOutputsCli, InfoPrintsTheMassProperties) {
  const CliResult r = run_cli({"info", "builtin:box:0.3x0.2x0.1", "--mass", "3"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("volume        0.006 m^3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mass          3 kg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("principal"), std::string::npos) << r.out;
}

TEST(MassOutputsCli, ANonPositiveMassOrDensityIsOneLine) {
  for (const char* flag : {"--mass", "--density"})
    for (const char* value : {"0", "-2", "nan"}) {
      const CliResult r = run_cli({"info", "builtin:box", flag, value});
      EXPECT_EQ(r.status, 1) << flag << " " << value << ": " << r.err;
      EXPECT_EQ(graspmap::test::count_lines(r.err), 1u) << r.err;
      EXPECT_NE(r.err.find(flag), std::string::npos) << r.err;
    }
}

}  // namespace
