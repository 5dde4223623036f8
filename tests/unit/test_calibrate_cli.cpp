// `graspmap calibrate` and `plan --calibration` as a user runs them: the
// calibrated run adds p_success and nothing else; a bad or unfitting
// cal.json is one line, exit 1, nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "graspmap/plan/calibration.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"

using namespace graspmap;
using nlohmann::json;

namespace {

const char* kMetric = "superimposition+coplanarity";  // --metric 7

// Hand-made trials of metric 7 with the default gripper: a violator at 0.3
// and a tie at 0.6.
json trials_json() {
  json t = json::array();
  const std::vector<std::pair<double, bool>> trials = {{0.0, false}, {0.3, true},  {0.35, false}, {0.6, false},
                                                       {0.6, true},  {0.8, true}, {0.95, true}};
  for (const auto& [s, ok] : trials) t.push_back({{"scores", {{kMetric, s}}}, {"success", ok}});
  return {{"format_version", 1}, {"gripper", {{"name", "robotiq-2f85"}}}, {"protocol", {{"force_max", 20}}},
          {"trials", t}};
}

std::vector<std::string> plan_args(const std::string& out) {
  return {"plan", "--target", "builtin:box", "--metric", "7", "--top", "5", "--threads", "2", "--quiet",
          "--formats", "ply,json", "--out", out};
}

}  // namespace

TEST(CalibrateCli, PlanWithCalibrationAddsExactlyPSuccess) {
  test::ScratchDir dir;
  const std::string d = dir.path.string();
  std::ofstream(d + "/trials.json") << trials_json().dump();
  auto c = test::run_cli({"calibrate", d + "/trials.json", "-o", d + "/cal.json"});
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("wrote " + d + "/cal.json"), std::string::npos) << c.out;
  const Calibration cal = read_calibration(d + "/cal.json");
  const CalibrationCurve& curve = require_curve(cal, "cal", kMetric, "robotiq-2f85");

  auto plain = test::run_cli(plan_args(d + "/plain"));
  ASSERT_EQ(plain.status, 0) << plain.err;
  std::vector<std::string> args = plan_args(d + "/cal");
  args.insert(args.end(), {"--calibration", d + "/cal.json"});
  auto calibrated = test::run_cli(args);
  ASSERT_EQ(calibrated.status, 0) << calibrated.err;

  const test::Ply a = test::read_ply(d + "/plain/map.ply"), b = test::read_ply(d + "/cal/map.ply");
  std::vector<std::string> names = a.names;
  names.push_back("p_success");
  EXPECT_EQ(b.names, names);
  EXPECT_EQ(b.comments, a.comments);
  ASSERT_EQ(b.count, a.count);
  for (const auto& [name, column] : a.columns) EXPECT_EQ(b.columns.at(name), column) << name;
  for (size_t v = 0; v < b.count; ++v)
    ASSERT_EQ(b.columns.at("p_success")[v], sim::calibrated_probability(curve.steps, a.columns.at("score")[v]));

  json ga = json::parse(test::slurp(d + "/plain/grasps.json")), gb = json::parse(test::slurp(d + "/cal/grasps.json"));
  ASSERT_FALSE(gb["grasps"].empty());
  for (json& g : gb["grasps"]) {
    ASSERT_TRUE(g.contains("p_success"));
    EXPECT_EQ(g["p_success"].get<double>(), sim::calibrated_probability(curve.steps, g["score"].get<double>()));
    g.erase("p_success");
  }
  for (const char* k : {"engine", "run", "seconds"}) ga.erase(k), gb.erase(k);
  EXPECT_EQ(gb, ga);

  // The viewer's data carries the per-voxel array only when calibrated.
  for (const bool with : {false, true}) {
    std::vector<std::string> html = plan_args(d + "/html" + std::to_string(with));
    html[html.size() - 3] = "html";
    if (with) html.insert(html.end(), {"--calibration", d + "/cal.json"});
    ASSERT_EQ(test::run_cli(html).status, 0);
    const std::string page = test::slurp(d + "/html" + std::to_string(with) + "/map.html");
    EXPECT_EQ(page.find("\"p_success\":{\"offset\":") != std::string::npos, with);
  }
}

TEST(CalibrateCli, UnfittingOrBadCalibrationIsOneLineAndWritesNothing) {
  test::ScratchDir dir;
  const std::string d = dir.path.string();
  json other = trials_json();
  other["gripper"]["name"] = "yumi";
  std::ofstream(d + "/yumi.json") << other.dump();
  ASSERT_EQ(test::run_cli({"calibrate", d + "/yumi.json", "-o", d + "/yumi-cal.json", "--quiet"}).status, 0);
  std::ofstream(d + "/broken.json") << "{\"format_version\": 1, \"curves\": [";
  for (const std::string& cal : {d + "/yumi-cal.json", d + "/broken.json", d + "/missing.json"}) {
    std::vector<std::string> args = plan_args(d + "/out");
    args.insert(args.end(), {"--calibration", cal});
    auto r = test::run_cli(args);
    EXPECT_EQ(r.status, 1) << cal;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_EQ(r.err.rfind("graspmap: error: calibration '" + cal + "'", 0), 0u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d + "/out/map.ply")) << cal;
    EXPECT_FALSE(std::filesystem::exists(d + "/out/grasps.json")) << cal;
  }
  // calibrate's own refusals: one line, exit 1, no cal.json.
  std::ofstream(d + "/bad.json") << "[1, 2]";
  auto r = test::run_cli({"calibrate", d + "/bad.json", "-o", d + "/none.json"});
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d + "/none.json"));
}
