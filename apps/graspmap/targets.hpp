// From the command line's targets and reader flags to one voxel set
// (docs/readers.md): reader options, the default leaf rule, several views.
#pragma once

#include <string>
#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/plugin_host.hpp"
#include "graspmap/core/voxel_set.hpp"
#include "options.hpp"

namespace CLI {
class App;
}

namespace graspmap::app {

// --voxels, --units, --scale, --transform, --register, --reader-option.
void add_reader_flags(CLI::App* c, RunOptions& o);

// --layout auto|dense|sparse and --max-memory BYTES (grid_layout.hpp):
// everywhere a target is prepared.
void add_layout_flags(CLI::App* c, std::string& layout, uint64_t& max_memory);

// Readers that voxelise continuous geometry and so take a leaf size (the
// default leaf rule applies to them only).
bool reader_voxelises(const std::string& reader_name);

// min(W/8, D/2, T/2) of the gripper, and a sentence saying which term won.
double default_leaf(const Gripper& g, std::string* why);

struct LoadedTargets {
  VoxelSet set;
  std::string reader;   // plugin name
  std::string source;   // the targets, ';'-joined
  std::string sha256;   // of the one file, or of the list of per-file hashes
};

// Reads every target (RunOptions::targets, or RunOptions::target) with the
// reader flags. `gripper` (may be null) gives the default leaf when no
// --leaf/--voxels was given and the reader voxelises; the choice is printed
// unless quiet. Several targets: with --register one read of the joined
// source "a;b" (the cloud reader aligns the views by ICP), else one read per
// target, merged (every target must give the same leaf). Throws.
LoadedTargets load_targets(const PluginRegistry& reg, const RunOptions& o, const Gripper* gripper);

}  // namespace graspmap::app
