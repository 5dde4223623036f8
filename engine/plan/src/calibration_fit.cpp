// fit_calibration: trials.json files in, one isotonic curve per metric and
// gripper out.
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "graspmap/io/sha256.hpp"
#include "graspmap/plan/calibration.hpp"

namespace graspmap {

namespace calibration_internal {

using nlohmann::json;

// The (score, success) pairs of one metric under one gripper.
struct Samples {
  std::vector<double> scores;
  std::vector<bool> success;
};

using SampleTable = std::map<std::pair<std::string, std::string>, Samples>;  // (gripper, metric)

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read trials file '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// trials.json's "gripper": an object with a "name" (as grasps.json writes
// it), or the name alone.
std::string gripper_name(const json& doc, const std::string& where) {
  const json* g = doc.contains("gripper") ? &doc["gripper"] : nullptr;
  if (g && g->is_string()) return g->get<std::string>();
  if (g && g->is_object() && g->contains("name") && (*g)["name"].is_string()) return (*g)["name"].get<std::string>();
  throw std::runtime_error(where + ": \"gripper\" must be a name or an object with a \"name\"");
}

// Adds one file's trials to the table; returns its protocol's JSON text.
std::string add_trials(const json& doc, const std::string& where, SampleTable& table) {
  if (!doc.is_object() || !doc.contains("format_version") || doc["format_version"] != 1)
    throw std::runtime_error(where + ": not a trials.json of format_version 1");
  if (!doc.contains("protocol") || !doc["protocol"].is_object())
    throw std::runtime_error(where + ": \"protocol\" must be an object");
  const std::string gripper = gripper_name(doc, where);
  if (!doc.contains("trials") || !doc["trials"].is_array())
    throw std::runtime_error(where + ": \"trials\" must be an array");
  size_t n = 0;
  for (const json& t : doc["trials"]) {
    const std::string at = where + ": trial " + std::to_string(n++);
    if (!t.is_object() || !t.contains("success") || !t["success"].is_boolean())
      throw std::runtime_error(at + ": \"success\" must be true or false");
    if (!t.contains("scores") || !t["scores"].is_object())
      throw std::runtime_error(at + ": \"scores\" must be an object of metric name: score");
    for (const auto& kv : t["scores"].items()) {
      if (!kv.value().is_number()) throw std::runtime_error(at + ": the score of '" + kv.key() + "' is not a number");
      const double s = kv.value().get<double>();
      if (!(s >= 0 && s <= 1)) throw std::runtime_error(at + ": the score of '" + kv.key() + "' lies outside [0, 1]");
      Samples& into = table[{gripper, kv.key()}];
      into.scores.push_back(s);
      into.success.push_back(t["success"].get<bool>());
    }
  }
  return doc["protocol"].dump();
}

}  // namespace calibration_internal

Calibration fit_calibration(const std::vector<std::string>& trials_paths) {
  using namespace calibration_internal;
  if (trials_paths.empty()) throw std::runtime_error("calibrate: give at least one trials.json");
  Calibration c;
  SampleTable table;
  for (const std::string& path : trials_paths) {
    const std::string bytes = read_bytes(path);
    json doc = json::parse(bytes, nullptr, false);
    if (doc.is_discarded()) throw std::runtime_error(path + ": not valid JSON");
    const std::string protocol = add_trials(doc, path, table);
    // One cal.json speaks of one protocol: a success under other loads or
    // limits is another event, and pooling the two would fit neither.
    if (!c.inputs.empty() && protocol != c.protocol_json)
      throw std::runtime_error(path + ": its protocol differs from " + c.inputs.front().path +
                               "'s; calibrate trials of one protocol at a time");
    c.protocol_json = protocol;
    c.inputs.push_back({path, io::string_sha256(bytes)});
  }
  for (const auto& [key, samples] : table)
    c.curves.push_back({key.second, key.first, sim::isotonic_fit(samples.scores, samples.success)});
  if (c.curves.empty()) throw std::runtime_error("calibrate: the trials files hold no scored trial");
  return c;
}

}  // namespace graspmap
