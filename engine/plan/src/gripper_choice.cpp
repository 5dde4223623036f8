#include "graspmap/plan/gripper_choice.hpp"

#include "graspmap/io/gripper_file.hpp"

namespace graspmap {

GripperChoice::GripperChoice(const std::string& name) : preset_(is_gripper_preset(name)) {
  gripper_ = preset_ ? gripper_preset_region(name) : io::load_gripper_file(name, &model_);
}

GripperChoice::GripperChoice(Gripper given) : gripper_(std::move(given)) { validate_gripper(gripper_); }

Gripper GripperChoice::at_leaf(double leaf) && {
  return preset_ ? gripper_preset(gripper_.name, leaf) : std::move(gripper_);
}

}  // namespace graspmap
