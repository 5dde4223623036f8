// The wrench metric (id 8, docs/metrics.md) through the real command:
// `plugins` lists it with its terms, `plan --metric 8` and `--metric 1,8`
// write its terms beside the probe terms (and only in its own folder), each
// grasp's score is f x epsilon / mu of its own terms, the reference backend
// and the sparse layout give the same bits as cpu dense, the cuda backend
// refuses it in one line, and a bad parameter or an L-infinity space past
// its limit is one line. Skipped where the plugin was not built (no Qhull).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_cli.hpp"

namespace {

using graspmap::test::CliResult;
using graspmap::test::run_cli;
using graspmap::test::ScratchDir;
using graspmap::test::slurp;
using nlohmann::json;

bool wrench_built() {
  static const bool built = run_cli({"plugins"}).out.find("  wrench ") != std::string::npos;
  return built;
}

class WrenchCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!wrench_built()) GTEST_SKIP() << "the wrench metric was not built (no Qhull)";
  }
};

// A 6 x 5 x 4 cm box at 1 cm, two rolls: few enough candidates to hull each
// one in a test (a hull costs milliseconds, docs/metrics.md).
std::vector<std::string> plan_args(const ScratchDir& dir, const std::string& metric) {
  return {"plan", "--target", "builtin:box:0.06x0.05x0.04", "--leaf", "0.01", "--rolls", "2", "--gripper", "simple", "--metric",
          metric, "--top", "20", "--formats", "json,ply", "--quiet", "--out", dir.str()};
}

TEST_F(WrenchCli, PluginsListsItWithItsTerms) {
  const CliResult r = run_cli({"plugins"});
  ASSERT_EQ(r.status, 0) << r.err;
  const size_t at = r.out.find("  wrench ");
  ASSERT_NE(at, std::string::npos);
  // Its three lines: name and needs, path, parameters, then its terms.
  const std::string entry = r.out.substr(at, r.out.find("terms:", at) + 30 - at);
  EXPECT_NE(entry.find("id 8"), std::string::npos) << entry;
  EXPECT_NE(entry.find("contacts"), std::string::npos) << entry;
  EXPECT_NE(entry.find("cpu only"), std::string::npos) << entry;
  EXPECT_NE(entry.find("mu=0.5 cone_edges=8 torque_scale=0"), std::string::npos) << entry;
  EXPECT_NE(entry.find("terms: epsilon contacts"), std::string::npos) << entry;
}

TEST_F(WrenchCli, GraspsCarryEpsilonAndContactsAndScoreFromThem) {
  ScratchDir dir;
  std::vector<std::string> args = plan_args(dir, "1,8");
  args.insert(args.end(), {"--param", "mu=0.4"});
  const CliResult r = run_cli(args);
  ASSERT_EQ(r.status, 0) << r.err;
  const json w = json::parse(slurp(dir.str() + "/wrench/grasps.json"));
  EXPECT_EQ(w["metric"]["id"], 8);
  ASSERT_FALSE(w["grasps"].empty());
  for (const json& g : w["grasps"]) {
    const json& t = g["terms"];
    ASSERT_TRUE(t.contains("epsilon")) << g.dump();
    ASSERT_TRUE(t.contains("contacts")) << g.dump();
    EXPECT_GE(t["contacts"].get<double>(), 2);
    const double f = std::max(0.0, 1 - 10.0 * t["collisions"].get<double>() / t["region_total"].get<double>());
    EXPECT_NEAR(g["score"].get<double>(), std::min(1.0, f * t["epsilon"].get<double>() / 0.4), 1e-12) << g.dump();
  }
  const json s = json::parse(slurp(dir.str() + "/superimposition/grasps.json"));
  ASSERT_FALSE(s["grasps"].empty());
  for (const json& g : s["grasps"]) {
    EXPECT_FALSE(g["terms"].contains("epsilon"));
    EXPECT_FALSE(g["terms"].contains("contacts"));
  }
}

TEST_F(WrenchCli, ReferenceBackendAndSparseLayoutGiveTheSameBits) {
  ScratchDir cpu, ref, sparse;
  ASSERT_EQ(run_cli(plan_args(cpu, "8")).status, 0);
  std::vector<std::string> a = plan_args(ref, "8");
  a.insert(a.end(), {"--backend", "reference"});
  const CliResult rr = run_cli(a);
  ASSERT_EQ(rr.status, 0) << rr.err;
  std::vector<std::string> b = plan_args(sparse, "8");
  b.insert(b.end(), {"--layout", "sparse", "--threads", "1"});
  const CliResult rs = run_cli(b);
  ASSERT_EQ(rs.status, 0) << rs.err;
  const std::string map = slurp(cpu.str() + "/map.ply");
  EXPECT_EQ(map, slurp(ref.str() + "/map.ply"));
  EXPECT_EQ(map, slurp(sparse.str() + "/map.ply"));
  const json c = json::parse(slurp(cpu.str() + "/grasps.json"));
  EXPECT_EQ(c["grasps"], json::parse(slurp(ref.str() + "/grasps.json"))["grasps"]);
  EXPECT_EQ(c["grasps"], json::parse(slurp(sparse.str() + "/grasps.json"))["grasps"]);
}

TEST_F(WrenchCli, CudaBackendRefusesItInOneLine) {
  ScratchDir dir;
  std::vector<std::string> a = plan_args(dir, "7,8");
  a.insert(a.end(), {"--backend", "cuda"});
  const CliResult r = run_cli(a, "GRASPMAP_CUDA_EMULATE=1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("metric 'wrench' reads contact geometry"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::ifstream(dir.str() + "/superimposition+coplanarity/grasps.json").good());
}

TEST_F(WrenchCli, BadParametersAreOneLine) {
  for (const char* bad : {"mu=-0.5", "cone_edges=2", "mu=nan"}) {
    ScratchDir dir;
    std::vector<std::string> a = plan_args(dir, "8");
    a.insert(a.end(), {"--param", bad});
    const CliResult r = run_cli(a);
    EXPECT_EQ(r.status, 1) << bad;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(std::string(bad).substr(0, std::string(bad).find('='))), std::string::npos) << r.err;
  }
}

// The simple gripper's 16 rays at 1 cm give the box's candidates up to 16
// contacts, past the L-infinity space's limit of 9^4 combinations.
TEST_F(WrenchCli, LinfPastItsLimitIsOneLineAndWritesNothing) {
  ScratchDir dir;
  std::vector<std::string> a = plan_args(dir, "8");
  a.insert(a.end(), {"--param", "gws_linf=1"});
  const CliResult r = run_cli(a);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--param gws_linf=1: a candidate has "), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(dir.str() + "/grasps.json").good());
}

}  // namespace
