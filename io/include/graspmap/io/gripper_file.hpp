// Gripper files (spec section 4): JSON in metres,
// {"name": "...", "region": {"width": W, "depth": D, "thickness": T},
//  "body": [{"min": [x,y,z], "max": [x,y,z]}, ...]}
#pragma once

#include <string>

#include "graspmap/gripper.hpp"

namespace graspmap::io {

Gripper parse_gripper_json(const std::string& text, const std::string& source);
Gripper load_gripper_file(const std::string& path);
// A preset name or a file path; presets are built at leaf size `leaf`.
Gripper resolve_gripper(const std::string& name_or_file, double leaf);

}  // namespace graspmap::io
