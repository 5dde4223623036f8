#include "graspmap/sim/gripper_parts.hpp"

#include <cmath>
#include <stdexcept>

namespace graspmap::sim {

GripperParts split_gripper(const Gripper& gripper) {
  const double half = gripper.width / 2, tol = 1e-9 * gripper.width;
  GripperParts parts;
  for (const Box& b : gripper.body) {
    if (std::fabs(b.lo.x - half) <= tol) parts.positive_jaw.push_back(b);
    else if (std::fabs(b.hi.x + half) <= tol) parts.negative_jaw.push_back(b);
    else parts.fixed.push_back(b);
  }
  for (const auto* side : {&parts.negative_jaw, &parts.positive_jaw})
    if (side->empty())
      throw std::runtime_error("gripper '" + gripper.name + "' has no jaw box on its " +
                               (side == &parts.negative_jaw ? "-x" : "+x") +
                               " side (a body box whose inner face lies in the plane of the region's face): "
                               "it cannot close on a target");
  return parts;
}

}  // namespace graspmap::sim
