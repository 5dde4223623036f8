#include "graspmap/io/gripper_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace graspmap::io {

namespace {

double number_at(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw std::runtime_error(where + ": \"" + key + "\" must be a number (metres)");
  return j[key].get<double>();
}

Vec3 vec3_at(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
    throw std::runtime_error(where + ": \"" + key + "\" must be an array of 3 numbers");
  for (const auto& v : j[key])
    if (!v.is_number()) throw std::runtime_error(where + ": \"" + key + "\" must hold numbers");
  return {j[key][0].get<double>(), j[key][1].get<double>(), j[key][2].get<double>()};
}

}  // namespace

Gripper parse_gripper_json(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("gripper file '" + source + "' is not valid JSON (" + e.what() +
                             "); see docs/grippers.md for the format");
  }
  const std::string where = "gripper file '" + source + "'";
  if (!j.is_object()) throw std::runtime_error(where + ": the top level must be an object");
  Gripper g;
  g.source = source;
  g.name = j.contains("name") && j["name"].is_string() ? j["name"].get<std::string>() : source;
  if (!j.contains("region") || !j["region"].is_object())
    throw std::runtime_error(where + ": needs a \"region\" object with width, depth, thickness");
  g.width = number_at(j["region"], "width", where + " region");
  g.depth = number_at(j["region"], "depth", where + " region");
  g.thickness = number_at(j["region"], "thickness", where + " region");
  if (j.contains("body")) {
    if (!j["body"].is_array()) throw std::runtime_error(where + ": \"body\" must be an array of boxes");
    for (size_t b = 0; b < j["body"].size(); ++b) {
      const auto& box = j["body"][b];
      std::string w = where + " body[" + std::to_string(b) + "]";
      if (!box.is_object()) throw std::runtime_error(w + " must be an object with min and max");
      g.body.push_back({vec3_at(box, "min", w), vec3_at(box, "max", w)});
    }
  }
  validate_gripper(g);
  return g;
}

Gripper load_gripper_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f)
    throw std::runtime_error("unknown gripper '" + path +
                             "': it is neither a preset (simple, robotiq-2f85, yumi) nor a readable file");
  std::stringstream ss;
  ss << f.rdbuf();
  if (ss.str().size() > (1u << 20)) throw std::runtime_error("gripper file '" + path + "' is larger than 1 MiB");
  return parse_gripper_json(ss.str(), path);
}

Gripper resolve_gripper(const std::string& name, double leaf) {
  if (is_gripper_preset(name)) return gripper_preset(name, leaf);
  return load_gripper_file(name);
}

}  // namespace graspmap::io
