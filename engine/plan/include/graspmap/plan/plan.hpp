// The plan facade: one request value in, one result value out. Everything
// between a request and its maps lives here (the target sources, the default
// leaf rule, the gripper resolved once at the real leaf, the layout, the
// backend, the region of interest, the W/2 suppression default, the map
// reduction and the best grasps); callers parse their arguments into a
// PlanRequest and print or export the PlanResult. Nothing here prints:
// what a caller may want to show while it runs comes through PlanObserver.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/core/mass_properties.hpp"
#include "graspmap/core/voxel_runs.hpp"
#include "graspmap/grid_layout.hpp"
#include "graspmap/influence.hpp"
#include "graspmap/io/run_state.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/plan/candidate_filters.hpp"
#include "graspmap/plan/fragile_spec.hpp"
#include "graspmap/plan/target_sources.hpp"
#include "graspmap/plugin_host.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/sweep.hpp"
#include "graspmap/target.hpp"

namespace graspmap {

// Where the candidates are scored. Mpi: this process's block through the
// cpu sweep; the caller splits and gathers (graspmap/backends/mpi/ranks.hpp).
enum class PlanBackend { Cpu, Reference, Cuda, Mpi };
const char* plan_backend_name(PlanBackend b);
std::optional<PlanBackend> plan_backend_from_name(const std::string& name);

struct PlanRequest {
  TargetSources target;
  std::string gripper = "robotiq-2f85";  // preset or gripper file
  std::optional<Gripper> gripper_given;  // a box gripper in metres instead of `gripper`
  bool score = true;                     // false: prepare the target only (no metric is selected)
  std::string metrics = "7";             // names or numbers, comma separated
  std::vector<std::string> params;       // metric parameters, NAME=VALUE each
  uint32_t rolls = 4;
  double standoff = 0;                   // metres the gripper backs away from the surface
  // Standoffs every candidate is scored at (--depths), the best kept per
  // metric, voxel and roll (the first listed on ties); empty: `standoff`
  // alone. At most 255, each finite and listed once.
  std::vector<double> depths;
  uint32_t top = 10;                     // best grasps per metric
  int threads = 0;                       // 0: all cores
  std::optional<Box> roi;                // candidates only with their voxel centre inside (metres)
  std::optional<Vec3> at;                // one voxel: the surface voxel at this point, every term counted
  double nms_radius = NAN;               // best-grasp suppression radius; NaN: W/2 of the gripper
  int normal_radius = 5;                 // normal estimator neighbourhood, voxels
  FragileSpec fragile;                   // voxels no grasp may touch; empty: none
  // Metres every body box must sweep back along -approach through free
  // voxels (graspmap/corridor.hpp); 0: no corridor is checked.
  double approach_clearance = 0;
  CandidateFilters filters;              // plans only (not `at`): cone and reach
  GridLayout layout = GridLayout::Auto;
  PlanBackend backend = PlanBackend::Cpu;
  std::vector<std::string> plugin_dirs;  // searched first
  // The process that holds every candidate checks their memory and, when
  // `output_folder` is given, the outputs' size against its disk.
  bool guard_resources = true;
  // Keep the occupied voxels (PreparedPlan::voxels) after the grid is built:
  // what capture trials are made of. Off, only the mass properties are kept.
  bool keep_voxels = false;
  // Keep every depth's scores (PlanResult::depth_scores) when each candidate
  // keeps its best: what a state made with depths holds.
  bool keep_depth_scores = false;
  std::string output_folder;
  // The target's mass: `mass` kg when given, else `density` kg/m^3 x its
  // occupied volume (mass_properties.hpp).
  std::optional<double> mass;
  double density = 200;
  // update (graspmap/plan/update.hpp): the state of an earlier plan with
  // the same score options. The voxels are then kept, the changed ones
  // found (PreparedPlan::changed) and the normals they cannot reach reused.
  std::shared_ptr<const io::RunState> earlier;
};

// What a caller may show while a plan is prepared, at the moment it happens.
class PlanObserver {
 public:
  virtual ~PlanObserver() = default;
  virtual void plugin_refused(const PluginNote&) {}
  virtual void default_leaf_chosen(const std::string& /*why*/) {}
  virtual void resolution_warning(const std::string& /*text*/) {}
  virtual void layout_planned(const LayoutPlan&) {}
  // A fragile pattern that matches none of the target's label names (all given).
  virtual void fragile_pattern_unmatched(const std::string& /*pattern*/, const std::vector<std::string>& /*labels*/) {}
  // A fragile box (as given) that holds no voxel of the target.
  virtual void fragile_box_empty(const std::string& /*box*/) {}
};

struct PlanHooks {
  PlanObserver* observer = nullptr;
  const std::atomic<bool>* cancel = nullptr;              // polled by the preparation and the sweep
  std::function<void(uint64_t, uint64_t)> progress;       // (candidates done, total), from one thread
  std::shared_ptr<const PluginRegistry> plugins;          // null: discovered from the request's folders
};

// A request prepared for scoring.
struct PreparedPlan {
  std::shared_ptr<const PluginRegistry> plugins;
  std::vector<SelectedMetric> metrics;
  Gripper gripper;
  std::string gripper_model;     // what a voxel-model gripper reduced to; empty otherwise
  PreparedTarget target;
  std::string input_sha256;
  std::vector<uint32_t> candidates;  // surface indices scored, ascending (roi applied, or the voxel at `at`)
  ProbeSetup setup;              // when scoring
  double nms_radius = 0;         // the request's, or W/2
  std::optional<Grid> fragile;   // with a fragile specification: its voxels (graspmap/fragile.hpp)
  FilterCounts filtered;         // candidates the request's filters removed before the sweep
  // The voxels the filters removed (surface indices, ascending) and, for
  // each, the filters that removed it (io::kFilteredByCone | kFilteredByReach).
  std::vector<uint32_t> filtered_voxels;
  std::vector<uint8_t> filtered_by;
  // The occupied voxels as sorted runs, from the read set that the grid
  // consumes, when the request keeps them (keep_voxels: a capture trial's
  // collision geometry) or compares them with an earlier plan's (update);
  // the mass properties come from the grid's words (grid_moments.hpp).
  std::shared_ptr<const VoxelRuns> voxels;
  MassProperties mass;
  // With an earlier state: the voxels occupied in exactly one of the two targets.
  std::shared_ptr<const ChangedVoxels> changed;
};

struct RankedGrasp : Grasp {
  uint32_t rank = 0;  // 1 is the best
};

struct MetricResult {
  MapValues map;                    // per candidate voxel: the best roll's score and that roll
  // A plan: the best grasps, best first. One voxel (`at`): every roll, in
  // roll order, ranked by score (ties: the lower roll first).
  std::vector<RankedGrasp> grasps;
};

struct PlanResult {
  std::unique_ptr<PreparedPlan> prepared;
  SweepResult sweep;                // over prepared->candidates
  std::vector<MetricResult> metrics;  // in the order of prepared->metrics
  // With a fragile specification (empty otherwise): 1 per fragile
  // candidate (the sweep's indexing, one block per depth as its terms;
  // every score of it is 0), and 1 per swept voxel that is itself fragile.
  std::vector<uint8_t> fragile;
  std::vector<uint8_t> fragile_voxel;
  // Whether metric m's candidate c, at the depth it kept, is fragile.
  bool fragile_at(size_t m, uint64_t c) const {
    return !fragile.empty() && fragile[sweep.depth_of(m, c) * sweep.candidates() + c];
  }
  // With an approach clearance (empty otherwise): each candidate's corridor
  // count (graspmap/corridor.hpp; above 0: every score of it is 0).
  std::vector<uint32_t> corridor;
  // With depths and PlanRequest::keep_depth_scores (empty otherwise): per
  // metric, every depth's score in the sweep's indexing (a fragile one 0),
  // as they were before each candidate kept its best.
  std::vector<std::vector<double>> depth_scores;
};

// A sweep's marks, indexed as PlanResult's (empty: not known).
struct CandidateMarks {
  std::vector<uint32_t> corridor;  // PlanResult::corridor
  std::vector<uint8_t> fragile;    // PlanResult::fragile
};

// The phases of a plan, for a caller that runs them apart (several
// processes each sweep a block of the candidates, one gathers them).
class Planner {
 public:
  explicit Planner(PlanRequest request, PlanHooks hooks = {});
  const PlanRequest& request() const { return request_; }
  // Plugins, metrics, gripper, target, grid, surface, normals, candidates
  // and resource guards; throws (Interrupted once the cancel flag is set).
  void prepare();
  const PreparedPlan& prepared() const { return *prepared_; }
  // Scores `voxels` (the candidates, or a block of them) with the request's
  // backend.
  SweepResult sweep(const std::vector<uint32_t>& voxels) const;
  // The maps and grasps of a sweep over every candidate; spends the planner.
  // `known`: the candidates' marks where the caller has them (an update:
  // the state's and the rescored ones'); the others are counted here.
  PlanResult finish(SweepResult sweep, CandidateMarks known = {}) &&;

 private:
  PlanRequest request_;
  PlanHooks hooks_;
  std::unique_ptr<PreparedPlan> prepared_;
};

// prepare, sweep every candidate, finish. Throws Interrupted when cancelled.
PlanResult run_plan_request(PlanRequest request, PlanHooks hooks = {});

}  // namespace graspmap
