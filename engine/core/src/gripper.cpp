#include "graspmap/core/gripper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace graspmap {

double Gripper::reach() const {
  auto corner_reach = [](const Box& b) {
    double r = 0;
    for (int c = 0; c < 8; ++c) {
      Vec3 p{(c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y, (c & 4) ? b.hi.z : b.lo.z};
      r = std::max(r, norm(p));
    }
    return r;
  };
  double r = corner_reach(region());
  for (const Box& b : body) r = std::max(r, corner_reach(b));
  return r;
}

const std::vector<std::string>& gripper_preset_names() {
  static const std::vector<std::string> names = {"simple", "robotiq-2f85", "yumi"};
  return names;
}

bool is_gripper_preset(const std::string& name) {
  const auto& n = gripper_preset_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

// Both jaws of a symmetric pair: +-[a, b] on x.
static void add_pair(std::vector<Box>& body, double a, double b, double y0, double y1, double z0,
                     double z1) {
  body.push_back({{a, y0, z0}, {b, y1, z1}});
  body.push_back({{-b, y0, z0}, {-a, y1, z1}});
}

Gripper gripper_preset_region(const std::string& name) {
  if (name == "simple" || name == "robotiq-2f85") return {name, "preset", 0.0835, 0.0358, 0.0191, {}};
  if (name == "yumi") return {name, "preset", 0.050, 0.030, 0.020, {}};
  throw std::runtime_error("unknown gripper '" + name +
                           "'; use one of simple, robotiq-2f85, yumi or a gripper JSON file "
                           "(see `graspmap grippers`)");
}

Gripper gripper_preset(const std::string& name, double h) {
  Gripper g = gripper_preset_region(name);
  const double W = g.width, D = g.depth, T = g.thickness;
  if (name == "robotiq-2f85") {
    add_pair(g.body, W / 2, W / 2 + 0.008, 0, D, -0.011, 0.011);       // jaw pads
    add_pair(g.body, W / 2, W / 2 + 0.016, -0.045, 0, -0.011, 0.011);  // finger links
    g.body.push_back({{-0.0675, -0.125, -0.0375}, {0.0675, -0.045, 0.0375}});  // base
    return g;
  }
  // simple and yumi: one-voxel shells.
  add_pair(g.body, W / 2, W / 2 + h, 0, D, -T / 2, T / 2);            // jaws
  g.body.push_back({{-W / 2 - h, -h, -T / 2}, {W / 2 + h, 0, T / 2}});  // palm
  return g;
}

std::string gripper_preset_summary(const std::string& name) {
  if (name == "simple") return "the thesis's simplified gripper: one-voxel jaws and palm";
  if (name == "yumi") return "ABB YuMi parallel jaw (Dex-Net): one-voxel jaws and palm";
  if (name == "robotiq-2f85") return "outline of the Robotiq 2F-85: jaw pads, finger links, base";
  return "";
}

void validate_gripper(const Gripper& g) {
  auto ok = [](double v) { return std::isfinite(v) && v > 0; };
  if (!ok(g.width) || !ok(g.depth) || !ok(g.thickness))
    throw std::runtime_error("gripper '" + g.name + "' (" + g.source +
                             "): width, depth and thickness must be finite and > 0");
  if (g.body.size() > kMaxBodyBoxes)
    throw std::runtime_error("gripper '" + g.name + "' (" + g.source + ") has " +
                             std::to_string(g.body.size()) + " body boxes; at most " +
                             std::to_string(kMaxBodyBoxes) + " are supported: merge some");
  for (size_t b = 0; b < g.body.size(); ++b) {
    const Box& x = g.body[b];
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(x.lo[a]) || !std::isfinite(x.hi[a]) || x.lo[a] > x.hi[a])
        throw std::runtime_error("gripper '" + g.name + "' (" + g.source + "): body box " +
                                 std::to_string(b) + " is not finite or has min > max");
  }
}

}  // namespace graspmap
