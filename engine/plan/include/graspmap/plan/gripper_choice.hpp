// A request's gripper, resolved once. Its region (W, D, T) never depends on
// the leaf size, so it feeds the default leaf rule before the leaf is known;
// a file (a box gripper, or a voxel model reduced to boxes) is read once, in
// metres; only a preset's one-voxel shell is shaped at the leaf, once.
#pragma once

#include <string>

#include "graspmap/core/gripper.hpp"

namespace graspmap {

class GripperChoice {
 public:
  // A preset name or a gripper file; throws for an unknown name or a bad file.
  explicit GripperChoice(const std::string& preset_or_file);
  // A gripper given in metres (validated, as a file's).
  explicit GripperChoice(Gripper given);
  // The name and region (a file's body too): enough for default_leaf.
  const Gripper& region() const { return gripper_; }
  // The gripper at leaf size `leaf`; the choice is spent.
  Gripper at_leaf(double leaf) &&;
  // What a voxel-model gripper reduced to; empty otherwise.
  const std::string& model() const { return model_; }

 private:
  bool preset_ = false;
  Gripper gripper_;
  std::string model_;
};

}  // namespace graspmap
