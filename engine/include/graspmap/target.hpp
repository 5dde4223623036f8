// From a source (file or builtin:name) to a prepared target: reader plugin ->
// voxel boxes -> grid (dense or sparse, grid_layout.hpp) -> surface voxels ->
// normals. The reader's boxes are released as soon as the grid is built.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/grid_layout.hpp"
#include "graspmap/influence.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/normals.hpp"
#include "graspmap/plugin_host.hpp"
#include "graspmap/surface.hpp"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap {

struct TargetRequest {
  std::string source;                                      // path or builtin:name
  std::string reader;                                      // empty: by prefix or extension
  std::vector<std::pair<std::string, std::string>> options;  // reader options (e.g. leaf)
};

// Runs the reader plugin; throws with its message (naming the source).
VoxelSet read_target(const PluginRegistry& reg, const TargetRequest& req, std::string* reader_name);

// Spec section 8: refuses h > W/2 (throws), returns warnings for h > W/6, > D, > T.
std::vector<std::string> check_resolution(double leaf, const Gripper& g);

// Voxels of margin the grid needs around the target for this gripper.
int32_t grid_margin(const Gripper& g, double leaf, double standoff);

struct PreparedTarget {
  std::string source, reader;
  std::map<std::string, std::string> info;
  double leaf = 0;
  Grid grid;
  LayoutPlan layout;  // both layouts' estimates and the one built (no brick flags)
  Surface surface;
  // Reader labels carried to the surface: surface_label[s] indexes
  // label_names, or is kNoLabel (an unlabelled voxel, or no labels at all:
  // then surface_label is empty).
  static constexpr uint32_t kNoLabel = 0xffffffffu;
  std::vector<std::string> label_names;
  std::vector<uint32_t> surface_label;
  uint64_t occupied = 0;
  double seconds_load = 0, seconds_prepare = 0;
};

// Builds grid, surface and normals from a read voxel set (consumed), in the
// layout of `layout` (plan_layout with grid_margin's margin; its brick flags
// are consumed). Throws Interrupted (cancel.hpp) between phases once
// normals.cancel is set.
// `device_surface`: the surface's 26-neighbour test runs on the cuda
// backend's device (sweep_device.hpp; the same voxels).
// `reuse`: the normals an earlier target lends (influence.hpp); only the
// others are estimated (the same bits: a normal depends on its
// normal_influence alone). Ignored with device_surface.
PreparedTarget prepare_target(VoxelSet&& set, LayoutPlan&& layout, const NormalParams& normals, int threads,
                              bool device_surface = false, const NormalReuse* reuse = nullptr);
// The same, planned here: `layout` requested against the memory budget
// (memory_budget_bytes); throws plan_layout's refusal.
PreparedTarget prepare_target(VoxelSet&& set, const Gripper& g, double standoff,
                              const NormalParams& normals, int threads, GridLayout layout = GridLayout::Dense);

}  // namespace graspmap
