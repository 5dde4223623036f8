// The gripper of a trial (spec section 1): its body boxes split into the two
// jaws, which slide along the closing axis, and the boxes fixed to the base.
#pragma once

#include <vector>

#include "graspmap/core/gripper.hpp"

namespace graspmap::sim {

struct GripperParts {
  std::vector<Box> negative_jaw;  // inner face in the plane x = -W/2
  std::vector<Box> positive_jaw;  // inner face in the plane x = +W/2
  std::vector<Box> fixed;         // everything else: welded to the base
};

// A box belongs to a jaw when its inner face lies in the region's -x or +x
// face plane (within 1e-9 of W). Throws std::runtime_error (one line) when a
// side has no such box.
GripperParts split_gripper(const Gripper& gripper);

}  // namespace graspmap::sim
