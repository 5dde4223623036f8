// cal.json (docs/outputs.md): written by `graspmap calibrate`, read and
// checked by `plan --calibration`.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "graspmap/plan/calibration.hpp"

namespace graspmap {

namespace calibration_internal {

using ojson = nlohmann::ordered_json;

[[noreturn]] void bad(const std::string& path, const std::string& why) {
  throw std::runtime_error("calibration '" + path + "': " + why);
}

size_t count_at(const ojson& step, size_t i, const std::string& path, const std::string& where) {
  if (!step[i].is_number_unsigned()) bad(path, where + ": trials and successes must be whole numbers");
  return step[i].get<size_t>();
}

// One step [score_lo, score_hi, p, trials, successes], checked against the
// one before it.
sim::CalibrationStep step_of(const ojson& s, const sim::CalibrationStep* before, const std::string& path,
                             const std::string& where) {
  if (!s.is_array() || s.size() != 5 || !s[0].is_number() || !s[1].is_number() || !s[2].is_number())
    bad(path, where + " must be [score_lo, score_hi, p, trials, successes]");
  sim::CalibrationStep st{s[0].get<double>(), s[1].get<double>(), count_at(s, 3, path, where),
                          count_at(s, 4, path, where)};
  if (!(st.score_lo >= 0 && st.score_lo <= st.score_hi && st.score_hi <= 1))
    bad(path, where + ": needs 0 <= score_lo <= score_hi <= 1");
  if (st.trials == 0 || st.successes > st.trials) bad(path, where + ": needs 0 <= successes <= trials, trials > 0");
  if (s[2].get<double>() != st.probability()) bad(path, where + ": p is not successes / trials");
  if (before && !(before->score_hi < st.score_lo)) bad(path, where + ": its scores overlap the step before it");
  if (before && !(before->probability() <= st.probability())) bad(path, where + ": p falls with the score");
  return st;
}

std::string text_at(const ojson& j, const char* key, const std::string& path, const std::string& where) {
  if (!j.contains(key) || !j[key].is_string()) bad(path, where + ": \"" + key + "\" must be a string");
  return j[key].get<std::string>();
}

}  // namespace calibration_internal

// Written by hand rather than with dump(2), which would spread every step
// over seven lines: one line per input and per step.
std::string encode_calibration(const Calibration& c) {
  using calibration_internal::ojson;
  std::string o = "{\n  \"format_version\": 1,\n  \"protocol\": " + ojson::parse(c.protocol_json).dump() +
                  ",\n  \"inputs\": [";
  for (size_t i = 0; i < c.inputs.size(); ++i)
    o += std::string(i ? "," : "") + "\n    " +
         ojson{{"path", c.inputs[i].path}, {"sha256", c.inputs[i].sha256}}.dump(-1, ' ', false,
                                                                               ojson::error_handler_t::replace);
  o += std::string(c.inputs.empty() ? "" : "\n  ") + "],\n  \"curves\": [";
  for (size_t k = 0; k < c.curves.size(); ++k) {
    const CalibrationCurve& curve = c.curves[k];
    size_t trials = 0, successes = 0;
    for (const sim::CalibrationStep& s : curve.steps) trials += s.trials, successes += s.successes;
    o += std::string(k ? "," : "") + "\n    {\"metric\": " +
         ojson(curve.metric).dump(-1, ' ', false, ojson::error_handler_t::replace) +
         ", \"gripper\": " + ojson(curve.gripper).dump(-1, ' ', false, ojson::error_handler_t::replace) +
         ", \"trials\": " + std::to_string(trials) + ", \"successes\": " + std::to_string(successes) +
         ", \"steps\": [";
    for (size_t s = 0; s < curve.steps.size(); ++s) {
      const sim::CalibrationStep& st = curve.steps[s];
      o += std::string(s ? "," : "") + "\n      " +
           ojson{st.score_lo, st.score_hi, st.probability(), st.trials, st.successes}.dump();
    }
    o += "\n    ]}";
  }
  return o + std::string(c.curves.empty() ? "" : "\n  ") + "]\n}\n";
}

Calibration read_calibration(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) calibration_internal::bad(path, "cannot read the file");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return parse_calibration(bytes.str(), path);
}

Calibration parse_calibration(const std::string& text, const std::string& path) {
  using namespace calibration_internal;
  const ojson j = ojson::parse(text, nullptr, false);
  if (j.is_discarded()) bad(path, "not valid JSON");
  if (!j.is_object() || !j.contains("format_version") || j["format_version"] != 1)
    bad(path, "not a cal.json of format_version 1 (write one with `graspmap calibrate`)");
  if (!j.contains("protocol") || !j["protocol"].is_object()) bad(path, "\"protocol\" must be an object");
  if (!j.contains("curves") || !j["curves"].is_array()) bad(path, "\"curves\" must be an array");
  Calibration c;
  c.protocol_json = j["protocol"].dump();
  if (!j.contains("inputs") || !j["inputs"].is_array()) bad(path, "\"inputs\" must be an array");
  for (const ojson& i : j["inputs"]) {
    if (!i.is_object()) bad(path, "an input must be an object {\"path\", \"sha256\"}");
    c.inputs.push_back({text_at(i, "path", path, "an input"), text_at(i, "sha256", path, "an input")});
  }
  for (size_t n = 0; n < j["curves"].size(); ++n) {
    const ojson& k = j["curves"][n];
    const std::string where = "curve " + std::to_string(n);
    if (!k.is_object()) bad(path, where + " must be an object");
    CalibrationCurve curve{text_at(k, "metric", path, where), text_at(k, "gripper", path, where), {}};
    if (find_curve(c, curve.metric, curve.gripper))
      bad(path, where + " repeats metric '" + curve.metric + "' under gripper '" + curve.gripper + "'");
    if (!k.contains("steps") || !k["steps"].is_array() || k["steps"].empty())
      bad(path, where + ": \"steps\" must be a non-empty array");
    for (size_t s = 0; s < k["steps"].size(); ++s)
      curve.steps.push_back(step_of(k["steps"][s], s ? &curve.steps.back() : nullptr, path,
                                    where + " step " + std::to_string(s)));
    c.curves.push_back(std::move(curve));
  }
  return c;
}

}  // namespace graspmap
