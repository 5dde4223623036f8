// `graspmap simulate` through the real command: a rod held across its middle
// succeeds, trials.json is the same for 1 and 2 threads, summary.json's
// statistics agree with a brute-force recount of trials.json, and every bad
// input is one line, exit 1, nothing written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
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

const std::string kRod = "builtin:box:0.03x0.03x0.3";  // 3 x 3 x 30 cm along z, centred on the origin

#ifdef GRASPMAP_HAVE_MUJOCO

// The roll of the surface voxel in the middle of the rod's -y face whose
// closing axis is across the rod (x): i, j, k, roll, from `local`.
std::vector<int> middle_grasp(const ScratchDir& dir) {
  const CliResult local = run_cli({"local", "--target", kRod, "--metric", "7", "--at", "0.005", "-0.015", "0.005",
                                   "--quiet", "--out", dir.str() + "/local"});
  EXPECT_EQ(local.status, 0) << local.err;
  const json g = json::parse(slurp(dir.str() + "/local/grasps.json"));
  for (const json& x : g["grasps"])
    if (std::abs(x["closing"][0].get<double>()) > 0.999 && x["score"].get<double>() > 0) {
      const json& v = x["voxel"];
      return {v[0].get<int>(), v[1].get<int>(), v[2].get<int>(), x["roll_index"].get<int>()};
    }
  ADD_FAILURE() << "no roll closes along x: " << g["grasps"].dump();
  return {0, 0, 0, 0};
}

std::string csv_row(const std::vector<int>& c) {
  return std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + "," + std::to_string(c[3]) +
         "\n";
}

json without_run(json j) {
  for (const char* k : {"engine", "run", "seconds", "trials_per_second"}) j.erase(k);
  return j;
}

TEST(SimulateCli, RodHeldAcrossItsMiddleSucceeds) {
  ScratchDir dir;
  const std::string csv = dir.write("middle.csv", "i,j,k,roll\n" + csv_row(middle_grasp(dir)));
  const CliResult r = run_cli({"simulate", "--target", kRod, "--metric", "7", "--candidates", csv, "--mass", "2",
                               "--quiet", "--out", dir.str() + "/sim"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json t = json::parse(slurp(dir.str() + "/sim/trials.json"));
  ASSERT_EQ(t["trials"].size(), 1u);
  EXPECT_TRUE(t["trials"][0]["success"].get<bool>()) << t["trials"][0].dump();
  EXPECT_EQ(t["target"]["mass"].get<double>(), 2.0);
  for (const char* f : {"trials.csv", "summary.json", "calibration.png"})
    EXPECT_TRUE(std::filesystem::exists(dir.path / "sim" / f)) << f;
}

TEST(SimulateCli, TrialsAreTheSameForOneAndTwoThreads) {
  ScratchDir dir;
  std::vector<json> runs;
  for (const char* threads : {"1", "2"}) {
    const std::string out = dir.str() + "/t" + threads;
    const CliResult r = run_cli({"simulate", "--target", kRod, "--metric", "7,1", "--candidates", "sample:6",
                                 "--threads", threads, "--quiet", "--out", out});
    ASSERT_EQ(r.status, 0) << r.err;
    runs.push_back(json::parse(slurp(out + "/trials.json")));
    EXPECT_EQ(without_run(json::parse(slurp(out + "/summary.json"))),
              without_run(json::parse(slurp(dir.str() + "/t1/summary.json"))));
  }
  EXPECT_EQ(runs[0]["trials"].size(), 6u);
  EXPECT_EQ(without_run(runs[0]), without_run(runs[1]));
}

// The Mann-Whitney AUC by pairs, and Spearman from average ranks, by hand.
double brute_auc(const std::vector<double>& s, const std::vector<bool>& ok) {
  double wins = 0, pairs = 0;
  for (size_t a = 0; a < s.size(); ++a)
    for (size_t b = 0; b < s.size(); ++b)
      if (ok[a] && !ok[b]) pairs += 1, wins += s[a] > s[b] ? 1 : s[a] == s[b] ? 0.5 : 0;
  return wins / pairs;
}

std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<double> r(v.size());
  for (size_t a = 0; a < v.size(); ++a) {
    double below = 0, equal = 0;
    for (double x : v) below += x < v[a], equal += x == v[a];
    r[a] = below + (equal + 1) / 2;
  }
  return r;
}

double brute_spearman(const std::vector<double>& x, const std::vector<double>& y) {
  const std::vector<double> a = average_ranks(x), b = average_ranks(y);
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / a.size(), mb += b[i] / b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i)
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  return sab / std::sqrt(saa * sbb);
}

TEST(SimulateCli, SummaryAgreesWithABruteForceRecountOfTheTrials) {
  ScratchDir dir;
  const std::string out = dir.str() + "/s";
  const CliResult r = run_cli({"simulate", "--target", kRod, "--metric", "7,4", "--candidates", "sample:12",
                               "--mass", "2", "--quiet", "--out", out});
  ASSERT_EQ(r.status, 0) << r.err;
  const json t = json::parse(slurp(out + "/trials.json")), s = json::parse(slurp(out + "/summary.json"));
  ASSERT_EQ(s["trials"].get<size_t>(), t["trials"].size());
  ASSERT_EQ(s["metrics"].size(), 2u);
  for (const auto& item : s["metrics"].items()) {
    const std::string metric = item.key();
    std::vector<double> score, held;
    std::vector<bool> ok;
    size_t successes = 0;
    for (const json& x : t["trials"]) {
      score.push_back(x["scores"][metric].get<double>());
      held.push_back(x["held"].get<double>());
      ok.push_back(x["success"].get<bool>());
      successes += ok.back();
    }
    EXPECT_EQ(s["successes"].get<size_t>(), successes);
    const json& m = s["metrics"][metric];
    if (successes == 0 || successes == ok.size())
      EXPECT_TRUE(m["auc"].is_null());
    else
      EXPECT_NEAR(m["auc"].get<double>(), brute_auc(score, ok), 1e-12) << metric;
    const double rho = brute_spearman(score, held);
    if (std::isfinite(rho)) EXPECT_NEAR(m["spearman"].get<double>(), rho, 1e-9) << metric;
    else EXPECT_TRUE(m["spearman"].is_null()) << metric;
  }
}

#endif  // GRASPMAP_HAVE_MUJOCO

// One line on stderr, exit 1, no output folder.
void expect_refused(const std::vector<std::string>& extra, const std::string& says) {
  ScratchDir dir;
  std::vector<std::string> args = {"simulate", "--target", kRod, "--metric", "7", "--quiet", "--out",
                                   dir.str() + "/out"};
  args.insert(args.end(), extra.begin(), extra.end());
  const CliResult r = run_cli(args);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(graspmap::test::count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "out")) << r.err;
}

#ifdef GRASPMAP_HAVE_MUJOCO

TEST(SimulateCli, BadInputIsOneLineAndWritesNothing) {
  ScratchDir files;
  expect_refused({"--mass", "0"}, "--mass");
  expect_refused({"--mass", "-1"}, "--mass");
  expect_refused({"--density", "0"}, "--density");
  expect_refused({"--trial-param", "grip_force=nan"}, "grip_force");
  expect_refused({"--trial-param", "no_such=1"}, "no_such");
  expect_refused({"--candidates", files.write("inside.csv", "1000,1000,1000,0\n")}, "not a surface voxel");
  std::vector<int> bad_roll = middle_grasp(files);
  bad_roll[3] = 9;
  expect_refused({"--candidates", files.write("roll.csv", csv_row(bad_roll))}, "roll");
  expect_refused({"--candidates", "sample:0"}, "sample:0");
  expect_refused({"--candidates", files.str() + "/absent.csv"}, "cannot be read");
  expect_refused({"--gripper", files.write("nojaws.json", R"({"name": "nojaws",
      "region": {"width": 0.08, "depth": 0.04, "thickness": 0.02}, "body": [{"min": [-0.06, -0.02, -0.02], "max": [0.06, 0, 0.02]}]})")},
                 "jaw");
}

#else

TEST(SimulateCli, WithoutMuJoCoSaysSoInOneLine) { expect_refused({}, "without MuJoCo"); }

#endif

}  // namespace
