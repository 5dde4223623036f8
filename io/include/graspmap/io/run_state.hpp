// The state file of a plan (`plan --state`, outputs.md "state.gmstate"):
// what `graspmap update` needs to re-score only the candidates a changed
// target touches. Binary, little-endian, versioned, with a checksum over
// its payload; counts and coordinates as variable-length integers, so that
// a map's state is a few bytes per candidate and roll.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/probe_terms.hpp"
#include "graspmap/core/voxel_runs.hpp"

namespace graspmap::io {

// The version this graspmap writes and the only one it reads.
constexpr uint32_t kRunStateVersion = 3;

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
  // Blocks of records: one per depth of --depths (each every candidate and
  // roll, depth-major), else 1.
  uint32_t depth_blocks = 1;
  std::vector<Index3> voxels;      // every surface voxel, ascending (k, j, i)
  std::vector<Vec3> normals;       // per surface voxel
  std::vector<uint8_t> candidate;  // per surface voxel: 1 when it was scored (the region of interest)
  std::vector<VoxelRun> fragile;   // the fragile voxels (--fragile), sorted by (k, j, i); empty without
  // Per record (the terms' indexing), 1 where it is fragile; empty
  // without fragile zones.
  std::vector<uint8_t> fragile_candidates;
  // What a metric that reads contacts (GM_NEEDS_CONTACTS) takes from the
  // whole target, metres: its centre of mass and radius of gyration.
  Vec3 centre_of_mass{0, 0, 0};
  double radius_of_gyration = 0;
  // Per candidate and roll (candidate * rolls + roll), its corridor count
  // (--approach-clearance); empty without a corridor.
  std::vector<uint32_t> corridor;
  // Per metric, its own terms (term_count per candidate and roll,
  // candidate-major, NaN: not computed); empty for a metric without terms.
  std::vector<std::vector<double>> metric_terms;
  // Per depth block, candidate (the surface voxels with candidate 1, in
  // order) and roll:
  std::vector<ProbeTerms> terms;   // (depth * candidates + candidate) * rolls + roll
  std::vector<uint8_t> settled;    // same indexing; empty when no candidate could be settled
  std::vector<std::vector<double>> scores;  // per metric, same indexing
};

class MappedFile;

// The per-candidate records of a state file (candidate * rolls + roll, in
// order), decoded one at a time: an update decodes the ones it reuses
// straight into its result and steps over the others, so that the state's
// terms and scores are never held as a second copy.
class StateRecords {
 public:
  uint64_t size() const { return count_; }
  uint64_t position() const { return next_; }
  bool has_settled() const { return settled_; }
  // The next record: its terms, its settled flag (0 where the state keeps
  // none) and one score per metric, scores[0, metrics).
  void read(ProbeTerms& terms, uint8_t& settled, double* scores);
  // Steps over the next record.
  void skip();
  // Throws (truncated or corrupt) unless every record was read or skipped
  // and the file ends with the last.
  void check_end() const;

 private:
  friend struct RunStateOpener;
  std::shared_ptr<const MappedFile> file_;
  std::string path_;
  size_t at_ = 0;
  uint64_t count_ = 0, next_ = 0;
  uint32_t metrics_ = 0;
  bool settled_ = false;
  std::vector<double> scratch_;  // skip()'s scores
};

// A state file opened: everything up to the records decoded into `head`
// (its terms, settled and scores left empty), the records to read in order.
struct OpenedRunState {
  RunState head;
  StateRecords records;
};

// The bytes of a state file.
std::string encode_run_state(const RunState& s);

// Opens a state file; throws std::runtime_error with one line naming `path`
// (missing, not a state file, an unknown version, a checksum that does not
// match, truncated or corrupt).
OpenedRunState open_run_state(const std::string& path);

// Reads a state file whole (open_run_state, then every record); throws as it does.
RunState read_run_state(const std::string& path);

}  // namespace graspmap::io
