// grasps.json (outputs.md): the best grasps of a run, or the rolls of a local
// analysis. Doubles are written in the shortest form that reads back to the
// same double (nlohmann::json's number serialiser).
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/core/probe_terms.hpp"

namespace graspmap::io {

struct GraspRecord {
  uint32_t rank = 0;
  double score = 0;
  Index3 voxel;
  Frame frame;
  std::array<double, 4> quaternion_wxyz{};
  uint32_t roll_index = 0;
  double roll_deg = 0;
  ProbeTerms terms;
  std::string material;  // the voxel's reader label (OBJ material); "" = none, not written
  int fragile = -1;      // terms.fragile: 1 or 0 in a run with fragile zones; -1 = none, not written
  double com_distance = 0;  // m, centre of mass to the closing line; written with the document's mass properties
  double p_success = -1;  // calibrated success probability (plan --calibration); < 0 = none, not written
  double standoff = NAN;  // the depth its frame was posed at (--depths); NaN = not written
  int64_t corridor_collisions = -1;  // terms.corridor_collisions with --approach-clearance; -1 = none, not written
  // The metric's own terms, in the order of GraspsDocument::metric_term_names;
  // NaN = not computed for this grasp, not written.
  std::vector<double> metric_terms;
};

// Candidate filters of a plan (grasps.json candidate_filters): each given
// filter with the candidates it removed before scoring.
struct CandidateFiltersRecord {
  bool cone = false, reach = false;
  Vec3 cone_axis;
  double cone_deg = 0;
  uint64_t cone_filtered = 0;
  Vec3 reach_centre;
  double reach_radius = 0;
  uint64_t reach_filtered = 0;
  uint64_t filtered = 0;  // by either
};

// target.mass_properties (outputs.md): the occupied voxels as a rigid body.
struct TargetMassRecord {
  double volume = 0, mass = 0, density = 0;     // m^3, kg, kg/m^3
  Vec3 centre_of_mass;
  std::array<double, 9> inertia{};              // kg m^2, row-major, about the centre of mass
  std::array<double, 3> principal_moments{};    // ascending
  std::array<Vec3, 3> principal_axes{};         // unit
};

struct GraspsDocument {
  std::string version, backend = "cpu";
  int threads = 1;
  // The grid the run used (engine.grid; written when grid_layout is set):
  // an engine choice like the backend, so outside the compared fields.
  std::string grid_layout;
  uint64_t grid_bytes = 0, dense_need = 0, sparse_need = 0, budget = 0;
  std::vector<std::string> command;
  std::string input_sha256;
  std::string source, reader;
  double leaf = 0;
  uint64_t occupied = 0, surface = 0;
  std::string normal_estimator;
  std::map<std::string, double> normal_params;
  Gripper gripper;
  std::string metric;
  int32_t metric_id = 0;
  std::vector<std::string> metric_term_names;  // the metric's own terms (gm_metric.term_names), written in `terms`
  std::vector<std::pair<std::string, double>> params;
  uint32_t rolls = 0;
  double standoff = 0, nms_radius = 0;
  std::vector<double> depths;  // --depths as swept; empty = not written
  uint32_t top_k = 0;
  uint64_t candidates = 0;
  double s_load = 0, s_prepare = 0, s_score = 0, s_write = 0;
  std::vector<GraspRecord> grasps;
  std::optional<TargetMassRecord> mass_properties;  // none: not written (a host that does not give them)
  // GM_TERM_* bits (plugin_abi.h): the terms the run computed. The others
  // are left out of `terms`, never written as 0 (outputs.md).
  uint32_t computed_terms = GM_TERMS_ALL;
  // --approach-clearance (approach_corridor; 0: none, not written) and the
  // candidates whose corridor held an occupied voxel.
  double approach_clearance = 0;
  uint64_t corridor_failed = 0;
  CandidateFiltersRecord filters;  // written when a filter was given
  bool grasps_are_route = false;   // the grasps are a route's steps (graspmap route's picture)
  // Local analysis only: the queried point.
  bool local = false;
  Vec3 at;
};

std::string encode_grasps_json(const GraspsDocument& d);
void write_grasps_json(const std::string& path, const GraspsDocument& d);

}  // namespace graspmap::io
