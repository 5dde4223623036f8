// A finished plan as its files see it: the documents of grasps.json and
// map.ply per metric (graspmap/io), and the exporters that write them. The
// command and the Python module write their outputs through these, so both
// write the same bytes for the same request.
#pragma once

#include <string>
#include <vector>

#include "graspmap/io/grasps_json.hpp"
#include "graspmap/io/map_ply.hpp"
#include "graspmap/plan/calibration.hpp"
#include "graspmap/plan/exporters.hpp"
#include "graspmap/plan/plan.hpp"

namespace graspmap {

// What the outputs say about the run beyond the request: the command line
// it came from and, per metric (empty: none), the calibration curve whose
// p_success the outputs carry.
struct PlanOutputContext {
  std::vector<std::string> command;
  std::vector<const CalibrationCurve*> curves;
};

// grasps.json of metric `m` without its grasps (the run, the target, the
// gripper, the metric and the timings).
io::GraspsDocument plan_document(const PlanResult& result, const PlanRequest& request, size_t m,
                                 const PlanOutputContext& context);

// One best grasp of metric `m` as grasps.json records it.
io::GraspRecord grasp_record(const PlanResult& result, size_t m, const RankedGrasp& grasp);

// map.ply of metric `m`: every mapped voxel, its normal, map value, best roll
// and per-roll scores, and the run in its comments.
io::MapPlyData map_document(const PlanResult& result, const PlanRequest& request, size_t m);

// The folder of metric `m`'s files under `folder`: the folder itself for one
// metric, a subfolder named after the metric for several.
std::string metric_folder(const PlanResult& result, const std::string& folder, size_t m);

// Every metric's files under `folder` through `exporters`, pending in
// `pending` until the caller commits them; returns each metric's grasps.json
// document as written.
std::vector<io::GraspsDocument> export_plan(const PlanResult& result, const PlanRequest& request,
                                            const PlanOutputContext& context,
                                            const std::vector<const LoadedPlugin*>& exporters,
                                            const std::string& folder, PendingOutputs& pending);

// The outputs of a one-voxel request (`at`): grasps.json per metric, every
// roll of the voxel, written at once; returns the documents as written.
std::vector<io::GraspsDocument> write_local_outputs(const PlanResult& result, const PlanRequest& request, const PlanOutputContext& context,
                         const std::string& folder);

}  // namespace graspmap
