// Gripper files (spec section 4, docs/grippers.md): JSON in metres, either
//   {"name": "...", "region": {"width": W, "depth": D, "thickness": T},
//    "body": [{"min": [x,y,z], "max": [x,y,z]}, ...]}
// or an occupancy voxel model with a graspable box:
//   {"name": "...", "voxel_model": "model.bt",            (.bt, .ot or .binvox; relative to the JSON file)
//    "graspable_box": {"min": [x,y,z], "max": [x,y,z]},    (in the model's coordinates)
//    "axes": {"closing": "+x", "approach": "+y"}}          (optional: which model axes those are)
// Both are reduced to the same region + body form the engine uses for presets.
#pragma once

#include <string>

#include "graspmap/core/gripper.hpp"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::io {

// `model`, when given, receives what a voxel-model gripper reduced to
// ("voxel model PATH (bt, leaf H m: N body voxels in B boxes)"), for the
// user; it is left empty for presets and box files.
Gripper parse_gripper_json(const std::string& text, const std::string& source, std::string* model = nullptr);
Gripper load_gripper_file(const std::string& path, std::string* model = nullptr);
// A preset name or a file path; presets are built at leaf size `leaf`.
Gripper resolve_gripper(const std::string& name_or_file, double leaf, std::string* model = nullptr);

// The gripper frame's axes in the model's: gripper axis a (0 closing, 1
// approach, 2 binormal) is sign[a] * model axis axis[a]. A rotation (the
// binormal is closing x approach), never a mirror image.
struct ModelAxes {
  int axis[3] = {0, 1, 2};
  int sign[3] = {1, 1, 1};
};

// What a voxel model reduced to, for the user.
struct VoxelModelReduction {
  double leaf = 0;
  uint64_t occupied = 0;    // voxels of the model
  uint64_t region = 0;      // of them, centres inside the graspable box (not body)
  uint64_t body_voxels = 0; // the rest, covered by the body boxes
  size_t boxes = 0;         // body boxes after merging (may exceed kMaxBodyBoxes: then refused)
};

// Reduces the occupied voxels of `model` (a VoxelSet in its own lattice:
// voxel i spans [i h, (i+1) h]) to a gripper. `graspable` is in the model's
// coordinates (metres); in the gripper frame it becomes the region
// |x| <= W/2, 0 <= y <= D, |z| <= T/2, so the frame's origin is the centre
// of the box's face at the palm side (least approach coordinate). A voxel
// whose centre lies in the box is region, not body; the other voxels are
// merged greedily into boxes: from each voxel not yet in a box, in scan
// order (closing fastest, then approach, then binormal), a run along the
// closing axis, grown along the approach axis while the next row is body,
// then along the binormal while the next layer is (crossing voxels of
// earlier boxes: boxes may overlap). Deterministic; a solid box becomes
// one box, and the boxes cover exactly the body voxels. `where` prefixes
// every message. Throws std::runtime_error with one line for an empty
// model, a graspable box that is empty or not inside the model's bounding
// box, no body voxel, a model too large to reduce, or more body boxes than
// kMaxBodyBoxes.
Gripper gripper_from_voxel_model(const VoxelSet& model, const Box& graspable, const ModelAxes& axes,
                                 const std::string& name, const std::string& where,
                                 VoxelModelReduction* reduction = nullptr);

// Reads a gripper's voxel model: .bt / .ot through liboctomap (the octree
// reader), .binvox through the binvox codec. Throws one line naming `path`.
VoxelSet read_voxel_model(const std::string& path);

// Whether `path` names a voxel model by its extension (.bt, .ot, .binvox).
bool is_voxel_model_path(const std::string& path);

}  // namespace graspmap::io
