// Calibrated scores: the pool-adjacent-violators fit against an exhaustive
// isotonic fit, the lookup at step edges, cal.json's round trip and its
// refusals (graspmap/plan/calibration.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "graspmap/io/sha256.hpp"
#include "graspmap/plan/calibration.hpp"
#include "run_cli.hpp"

using namespace graspmap;
using nlohmann::json;
using sim::CalibrationStep;

namespace {

// The least-squares monotone fit by brute force: every split of the distinct
// scores into contiguous runs, each run at its mean, keeping the runs'
// means non-decreasing; the one of least squared error. Returns the fitted
// value of each distinct score, ascending.
std::vector<double> brute_isotonic(const std::vector<double>& rate, const std::vector<double>& weight) {
  const size_t n = rate.size();
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> fit;
  for (uint32_t cuts = 0; cuts < (1u << (n - 1)); ++cuts) {
    std::vector<double> f(n);
    double prev = -1, sse = 0;
    bool monotone = true;
    for (size_t a = 0; a < n;) {
      size_t b = a + 1;
      while (b < n && !(cuts >> (b - 1) & 1)) ++b;
      double w = 0, s = 0;
      for (size_t i = a; i < b; ++i) w += weight[i], s += weight[i] * rate[i];
      const double mean = s / w;
      if (mean < prev - 1e-12) monotone = false;
      prev = mean;
      for (size_t i = a; i < b; ++i) f[i] = mean, sse += weight[i] * (rate[i] - mean) * (rate[i] - mean);
      a = b;
    }
    if (monotone && sse < best - 1e-12) best = sse, fit = f;
  }
  return fit;
}

std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

json protocol() { return {{"grip_force", 60}, {"force_max", 20}, {"torque_max", 0.5}, {"slip_m", 0.005}}; }

// A trials.json of spec simulate.md section 4, reduced to what calibrate
// reads: one trial per (scores, success).
json trials_doc(const std::string& gripper, const std::vector<std::pair<json, bool>>& trials, json proto = protocol()) {
  json t = json::array();
  for (const auto& [scores, success] : trials)
    t.push_back({{"voxel", {0, 0, 0}}, {"roll_index", 0}, {"scores", scores}, {"success", success},
                 {"failure", success ? json(nullptr) : json("slipped")}, {"held", success ? 1.0 : 0.5}});
  return {{"format_version", 1}, {"engine", {{"version", "test"}}}, {"gripper", {{"name", gripper}}},
          {"protocol", proto}, {"trials", t}};
}

}  // namespace

TEST(IsotonicCalibration, MatchesAnExhaustiveFitOnEverySmallInput) {
  const double levels[4] = {0, 0.25, 0.5, 0.75};
  for (size_t n = 1; n <= 6; ++n) {
    uint32_t combos = 1;
    for (size_t i = 0; i < n; ++i) combos *= 8;  // a score level and an outcome per trial
    for (uint32_t c = 0; c < combos; ++c) {
      std::vector<double> scores;
      std::vector<bool> success;
      for (size_t i = 0; i < n; ++i) {
        const uint32_t digit = c >> (3 * i) & 7;
        scores.push_back(levels[digit & 3]);
        success.push_back(digit >> 2);
      }
      const std::vector<CalibrationStep> steps = sim::isotonic_fit(scores, success);
      std::vector<double> distinct, rate, weight;
      for (double l : levels) {
        double t = 0, s = 0;
        for (size_t i = 0; i < n; ++i)
          if (scores[i] == l) t += 1, s += success[i];
        if (t > 0) distinct.push_back(l), rate.push_back(s / t), weight.push_back(t);
      }
      const std::vector<double> fit = brute_isotonic(rate, weight);
      for (size_t d = 0; d < distinct.size(); ++d)
        ASSERT_NEAR(sim::calibrated_probability(steps, distinct[d]), fit[d], 1e-12) << "input " << c << " n " << n;
      size_t trials = 0;
      for (size_t s = 0; s < steps.size(); ++s) {
        trials += steps[s].trials;
        if (s) {
          ASSERT_LT(steps[s - 1].probability(), steps[s].probability());
          ASSERT_LT(steps[s - 1].score_hi, steps[s].score_lo);
        }
      }
      ASSERT_EQ(trials, n);
    }
  }
}

TEST(IsotonicCalibration, HandCaseWithTiesAndViolators) {
  // Rates by score: 0.1 1/1, 0.2 1/2, 0.3 0/1, 0.5 1/2, 0.9 1/1. The first
  // four pool into 3/6 (the last of them only because equal rates pool).
  const std::vector<CalibrationStep> steps =
      sim::isotonic_fit({0.5, 0.2, 0.9, 0.1, 0.3, 0.2, 0.5}, {true, false, true, true, false, true, false});
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].score_lo, 0.1);
  EXPECT_EQ(steps[0].score_hi, 0.5);
  EXPECT_EQ(steps[0].trials, 6u);
  EXPECT_EQ(steps[0].successes, 3u);
  EXPECT_EQ(steps[1].score_lo, 0.9);
  EXPECT_EQ(steps[1].trials, 1u);
  EXPECT_EQ(steps[1].successes, 1u);
}

TEST(IsotonicCalibration, LookupAtStepEdges) {
  const std::vector<CalibrationStep> steps = {{0.1, 0.3, 4, 1}, {0.4, 0.4, 2, 1}, {0.6, 0.8, 3, 3}};
  EXPECT_EQ(sim::calibrated_probability(steps, 0.0), 0.25);  // below the first: the first's
  EXPECT_EQ(sim::calibrated_probability(steps, 0.1), 0.25);
  EXPECT_EQ(sim::calibrated_probability(steps, 0.3), 0.25);
  EXPECT_EQ(sim::calibrated_probability(steps, std::nextafter(0.4, 0.0)), 0.25);  // between: the lower's
  EXPECT_EQ(sim::calibrated_probability(steps, 0.4), 0.5);
  EXPECT_EQ(sim::calibrated_probability(steps, std::nextafter(0.6, 0.0)), 0.5);
  EXPECT_EQ(sim::calibrated_probability(steps, 0.6), 1.0);
  EXPECT_EQ(sim::calibrated_probability(steps, 1.0), 1.0);  // above the last: the last's
  EXPECT_THROW(sim::calibrated_probability({}, 0.5), std::invalid_argument);
}

TEST(Calibration, FitsPerMetricAndGripperAndRoundTrips) {
  test::ScratchDir dir;
  const std::string d = dir.path.string();
  const std::string a = write_file(d + "/a.json", trials_doc("robotiq-2f85", {{{{"m1", 0.2}, {"m7", 0.9}}, true},
                                                                             {{{"m1", 0.6}, {"m7", 0.1}}, false},
                                                                             {{{"m1", 0.6}, {"m7", 0.5}}, true}})
                                                               .dump());
  const std::string b =
      write_file(d + "/b.json", trials_doc("yumi", {{{{"m1", 0.3}}, false}, {{{"m1", 0.8}}, true}}).dump());
  const Calibration c = fit_calibration({a, b});
  ASSERT_EQ(c.curves.size(), 3u);  // ascending (gripper, metric)
  EXPECT_EQ(c.curves[0].metric, "m1");
  EXPECT_EQ(c.curves[0].gripper, "robotiq-2f85");
  ASSERT_EQ(c.curves[0].steps.size(), 1u);  // 1/1 at 0.2 then 1/2 at 0.6: pooled
  EXPECT_EQ(c.curves[0].steps[0].trials, 3u);
  EXPECT_EQ(c.curves[0].steps[0].successes, 2u);
  EXPECT_EQ(c.curves[1].metric, "m7");
  EXPECT_EQ(c.curves[1].steps.size(), 2u);  // 0/1 at 0.1, then 2/2 from 0.5 to 0.9
  EXPECT_EQ(c.curves[2].gripper, "yumi");
  EXPECT_EQ(c.curves[2].steps.size(), 2u);
  ASSERT_EQ(c.inputs.size(), 2u);
  EXPECT_EQ(c.inputs[0].sha256, io::file_sha256(a));
  EXPECT_EQ(json::parse(c.protocol_json), protocol());

  const std::string bytes = encode_calibration(c);
  const json j = json::parse(bytes);
  EXPECT_EQ(j["format_version"], 1);
  EXPECT_EQ(j["curves"][1]["steps"][1], json::parse("[0.5, 0.9, 1.0, 2, 2]"));
  const Calibration back = read_calibration(write_file(d + "/cal.json", bytes));
  ASSERT_EQ(back.curves.size(), c.curves.size());
  for (size_t k = 0; k < c.curves.size(); ++k) {
    EXPECT_EQ(back.curves[k].metric, c.curves[k].metric);
    EXPECT_EQ(back.curves[k].gripper, c.curves[k].gripper);
    ASSERT_EQ(back.curves[k].steps.size(), c.curves[k].steps.size());
    for (size_t s = 0; s < c.curves[k].steps.size(); ++s) {
      EXPECT_EQ(back.curves[k].steps[s].score_lo, c.curves[k].steps[s].score_lo);
      EXPECT_EQ(back.curves[k].steps[s].score_hi, c.curves[k].steps[s].score_hi);
      EXPECT_EQ(back.curves[k].steps[s].trials, c.curves[k].steps[s].trials);
      EXPECT_EQ(back.curves[k].steps[s].successes, c.curves[k].steps[s].successes);
    }
  }
  EXPECT_EQ(encode_calibration(back), bytes);
  EXPECT_EQ(&require_curve(back, "cal.json", "m7", "robotiq-2f85"), &back.curves[1]);
  EXPECT_THROW(require_curve(back, "cal.json", "m7", "yumi"), std::runtime_error);
}

TEST(Calibration, RefusesMixedProtocolsAndMalformedTrials) {
  test::ScratchDir dir;
  const std::string d = dir.path.string();
  json other = protocol();
  other["force_max"] = 10;
  const std::string a = write_file(d + "/a.json", trials_doc("simple", {{{{"m1", 0.5}}, true}}).dump());
  const std::string b = write_file(d + "/b.json", trials_doc("simple", {{{{"m1", 0.5}}, true}}, other).dump());
  try {
    fit_calibration({a, b});
    FAIL() << "mixed protocols were accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("protocol differs"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fit_calibration({write_file(d + "/nan.json", trials_doc("simple", {{{{"m1", 1.5}}, true}}).dump())}),
               std::runtime_error);
  EXPECT_THROW(fit_calibration({write_file(d + "/x.json", "{\"format_version\": 1")}), std::runtime_error);
  EXPECT_THROW(fit_calibration({d + "/missing.json"}), std::runtime_error);
  EXPECT_THROW(fit_calibration({write_file(d + "/empty.json", trials_doc("simple", {}).dump())}), std::runtime_error);
}

TEST(Calibration, BadCalibrationFilesAreRefusedInOneLine) {
  test::ScratchDir dir;
  const std::string d = dir.path.string();
  const json good = json::parse(R"({"format_version": 1, "protocol": {}, "inputs": [],
    "curves": [{"metric": "m", "gripper": "g", "steps": [[0.1, 0.2, 0.5, 2, 1], [0.4, 0.6, 1.0, 1, 1]]}]})");
  EXPECT_NO_THROW(read_calibration(write_file(d + "/good.json", good.dump())));
  std::vector<std::pair<std::string, std::function<void(json&)>>> breaks = {
      {"version", [](json& j) { j["format_version"] = 2; }},
      {"no curves", [](json& j) { j.erase("curves"); }},
      {"no inputs", [](json& j) { j["inputs"] = json::object(); }},
      {"p", [](json& j) { j["curves"][0]["steps"][0][2] = 0.4; }},
      {"overlap", [](json& j) { j["curves"][0]["steps"][1][0] = 0.2; }},
      {"falls", [](json& j) { j["curves"][0]["steps"][1] = json::parse("[0.4, 0.6, 0.0, 1, 0]"); }},
      {"successes", [](json& j) { j["curves"][0]["steps"][0] = json::parse("[0.1, 0.2, 1.5, 2, 3]"); }},
      {"negative", [](json& j) { j["curves"][0]["steps"][0][3] = -2; }},
      {"outside", [](json& j) { j["curves"][0]["steps"][1][1] = 1.5; }},
      {"short", [](json& j) { j["curves"][0]["steps"][0] = json::parse("[0.1, 0.2, 0.5]"); }},
      {"repeat", [](json& j) { j["curves"].push_back(j["curves"][0]); }},
      {"no steps", [](json& j) { j["curves"][0]["steps"] = json::array(); }},
  };
  for (auto& [name, change] : breaks) {
    json j = good;
    change(j);
    try {
      read_calibration(write_file(d + "/" + name, j.dump()));
      ADD_FAILURE() << name << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("calibration '"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(read_calibration(write_file(d + "/text", "not json")), std::runtime_error);
}
