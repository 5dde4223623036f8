// From a request's target sources and reader options to one voxel set
// (docs/readers.md): the reader options, the default leaf rule, several
// views merged or registered.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/core/voxel_set.hpp"
#include "graspmap/plugin_host.hpp"

namespace graspmap {

struct TargetSources {
  std::vector<std::string> sources{"builtin:satellite"};  // files or builtin:NAME; several are merged
  std::string reader;           // plugin name; empty: by prefix or extension
  double leaf = NAN;            // NaN: the reader's own, or the default leaf rule
  uint32_t voxels = 0;          // voxels along the longest side instead of a leaf; 0: none
  std::string units;            // of a mesh or cloud file: m, cm, mm, um, km, in, ft
  double scale = NAN;           // applied after the units; NaN: none
  std::string transform;        // affine map after units and scale: 3, 12 or 16 numbers
  bool register_views = false;  // align several cloud views to the first (ICP)
  std::vector<std::string> options;  // extra reader options, "KEY=VALUE" each
  std::string source_name;      // what the outputs call the sources; empty: the sources, ';'-joined
  // Voxels handed over in memory (a caller's array) instead of reading the
  // sources: no reader runs, the leaf is theirs.
  std::shared_ptr<const VoxelSet> given_voxels;
};

// Readers that voxelise continuous geometry and so take a leaf size (the
// default leaf rule applies to them only).
bool reader_voxelises(const std::string& reader_name);

// min(W/8, D/2, T/2) of the gripper's region, and a sentence saying which
// term won (only the name and the region's dimensions are read).
double default_leaf(const Gripper& g, std::string* why);

struct LoadedTargets {
  VoxelSet set;
  std::string reader;   // plugin name
  std::string source;   // the sources, ';'-joined
  std::string sha256;   // of the one file, or of the list of per-file hashes
};

// Reads every source. `region` (may be null) gives the default leaf when no
// leaf or voxel count was given and the reader voxelises; `chose_leaf`, when
// given, then hears the rule's sentence before anything is read. Several sources: registered, one read
// of the joined source "a;b" (the cloud reader aligns the views by ICP);
// else one read per source, merged (every source must give the same leaf).
// Throws PlanRefused for a request that cannot be read as given, the
// reader's refusal otherwise.
LoadedTargets load_targets(const PluginRegistry& reg, const TargetSources& t, const Gripper* region,
                           const std::function<void(const std::string& why)>& chose_leaf = {});

}  // namespace graspmap
