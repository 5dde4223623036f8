// The state file of a plan (`plan --state`, outputs.md "state.gmstate"):
// what `graspmap update` needs to re-score only the candidates a changed
// target touches. Binary, little-endian, versioned, with a checksum over
// its payload; counts and coordinates as variable-length integers, so that
// a map's state is a few bytes per candidate and roll.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/probe_terms.hpp"
#include "graspmap/core/voxel_runs.hpp"

namespace graspmap::io {

// The version this graspmap writes and the only one it reads.
constexpr uint32_t kRunStateVersion = 1;

// The file's name inside a run's output folder.
constexpr const char* kRunStateFile = "state.gmstate";

struct RunState {
  uint32_t version = kRunStateVersion;
  // The options that shape the scores, as (name, exact text), in the order
  // the plan facade lists them (plan/update.hpp).
  std::vector<std::pair<std::string, std::string>> options;
  double leaf = 0;
  std::vector<VoxelRun> occupied;  // the target's occupied voxels, sorted by (k, j, i)
  uint32_t rolls = 0;
  uint32_t metrics = 0;
  std::vector<Index3> voxels;      // every surface voxel, ascending (k, j, i)
  std::vector<Vec3> normals;       // per surface voxel
  std::vector<uint8_t> candidate;  // per surface voxel: 1 when it was scored (the region of interest)
  // Per candidate (the surface voxels with candidate 1, in order) and roll:
  std::vector<ProbeTerms> terms;   // candidate * rolls + roll
  std::vector<uint8_t> settled;    // same indexing; empty when no candidate could be settled
  std::vector<std::vector<double>> scores;  // per metric, same indexing
};

// The bytes of a state file.
std::string encode_run_state(const RunState& s);

// Reads a state file; throws std::runtime_error with one line naming `path`
// (missing, not a state file, an unknown version, truncated or corrupt).
RunState read_run_state(const std::string& path);

}  // namespace graspmap::io
