// What the outputs say of a target's mass properties beyond
// mass_properties.hpp: the principal moments and axes of its inertia, and
// how far a grasp's closing line passes from its centre of mass.
#pragma once

#include <array>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/core/mass_properties.hpp"

namespace graspmap {

struct PrincipalInertia {
  std::array<double, 3> moments{};  // kg m^2, ascending
  std::array<Vec3, 3> axes{};       // unit, moments[a] about axes[a]; each axis's largest component positive
};

// The eigen decomposition of the inertia tensor about the centre of mass.
PrincipalInertia principal_inertia(const MassProperties& m);

// sqrt(trace(inertia) / (2 mass)), metres: the root mean square distance of
// the body's volume from its centre of mass (the wrench metric's default
// torque scale); 0 for a body without mass.
double radius_of_gyration(const MassProperties& m);

// The distance in metres from `point` to the grasp's closing line: the line
// along the frame's x (the closing axis) through the centre of the gripper's
// region, o + (D/2) y.
double closing_line_distance(const Vec3& point, const Frame& grasp, const Gripper& gripper);

}  // namespace graspmap
