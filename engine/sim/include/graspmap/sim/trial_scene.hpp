// The MuJoCo scene of a capture trial as MJCF text (MuJoCo 2.2.2 has no
// model-editing API). Everything is in the gripper frame: the base is the
// world, the jaws slide along x, and the target is one free body whose frame
// sits at its centre of mass, with a fixed number of box geoms that each
// trial fills with its crop (the unused ones collide with nothing), so one
// compiled model serves every trial of a target.
#pragma once

#include <string>

#include "graspmap/core/mass_properties.hpp"
#include "graspmap/sim/gripper_parts.hpp"
#include "graspmap/sim/trial_protocol.hpp"

namespace graspmap::sim {

// The jaws' drive, which the spec leaves open. A geared motor reflects a
// large mass onto the slide: with MuJoCo's default contact softness the
// penetration under grip_force grows as grip_force / that mass, and 5 kg
// keeps it near 0.2 mm. The damping caps the closing speed at W / close_s.
// Both jaws are coupled to move symmetrically (one drive, as a parallel
// gripper's linkage), so a load along the closing axis meets the mechanism,
// not only the other jaw's motor.
struct JawDrive {
  double reflected_mass = 5;  // kg
  double damping = 0;         // N s / m
};
JawDrive jaw_drive(const Gripper& gripper, const TrialProtocol& protocol);

// Names the trial looks up in the compiled model.
inline constexpr const char* kTargetBody = "target";
inline constexpr const char* kNegativeJawBody = "jaw_neg";
inline constexpr const char* kPositiveJawBody = "jaw_pos";

// `target_boxes` geoms are reserved on the target; `mass` gives its inertial.
// The jaws start at the region's faces and may open one `leaf` beyond them
// (a voxel cube whose centre is outside a jaw reaches at most 0.87 h into it).
std::string trial_scene_xml(const Gripper& gripper, const GripperParts& parts, const MassProperties& mass,
                            const TrialProtocol& protocol, int target_boxes, double leaf);

}  // namespace graspmap::sim
