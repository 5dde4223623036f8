// The gripper model of spec section 4: a graspable region and a body made of
// boxes, both in the gripper frame (x closing, y approach, z binormal).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap {

// The probes keep per-row body spans on the stack; more boxes than this are refused.
constexpr size_t kMaxBodyBoxes = 64;

struct Gripper {
  std::string name;
  std::string source;  // "preset" or the file it came from
  double width = 0;    // W, opening between the jaws' inner faces
  double depth = 0;    // D, from the palm-side face
  double thickness = 0;// T, jaw thickness
  std::vector<Box> body;

  // |x| <= W/2, 0 <= y <= D, |z| <= T/2.
  Box region() const { return {{-width / 2, 0, -thickness / 2}, {width / 2, depth, thickness / 2}}; }
  // Radius of the sphere around the origin that holds the region and the body.
  double reach() const;
};

// Names of the built-in presets, in listing order.
const std::vector<std::string>& gripper_preset_names();
bool is_gripper_preset(const std::string& name);
// A preset at leaf size h (`simple` and `yumi` are one-voxel shells of h).
Gripper gripper_preset(const std::string& name, double leaf);
// A preset's name and region, without its body: what does not depend on the
// leaf size (the default leaf rule reads it before the leaf is known).
Gripper gripper_preset_region(const std::string& name);
// One-line description of a preset's body for `graspmap grippers`.
std::string gripper_preset_summary(const std::string& name);

// Throws std::runtime_error when dimensions are not finite and positive or a
// body box is inverted.
void validate_gripper(const Gripper& g);

}  // namespace graspmap
