// The plan facade's pieces below Planner (plan.hpp), one job each.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "graspmap/plan/plan.hpp"

namespace graspmap::plan_detail {

// The surface voxels whose centre lies inside `roi` (all without one);
// throws PlanRefused when there is none.
std::vector<uint32_t> voxels_in_roi(const PreparedTarget& t, const std::optional<Box>& roi);

// The surface voxel at point `p`; throws PointOutsideGrid or PointNotOnSurface.
uint32_t surface_voxel_at(const PreparedTarget& t, const Vec3& p);

// Every roll of a one-voxel sweep, in roll order, ranked by metric m's score,
// each posed at its depth.
std::vector<RankedGrasp> ranked_rolls(const PreparedPlan& p, const SweepResult& r, size_t m);

// Metric m's best grasps of a sweep, best first, suppressed within p.nms_radius.
std::vector<RankedGrasp> best_ranked(const PreparedPlan& p, const PlanRequest& q, const SweepResult& r, size_t m);

// Throws std::runtime_error (one line) unless `depths` (PlanRequest::depths) are
// at most 255 finite standoffs, each listed once.
void check_depths(const std::vector<double>& depths);

// The fragile grid of the request's specification over the prepared
// target; patterns matching no label and boxes holding no voxel are
// reported to `seen`. Throws one line for an unreadable label file.
Grid fragile_target_grid(const PreparedTarget& t, const FragileSpec& spec, PlanObserver* seen);

// The fragile flag of each candidate of `voxels` (voxel * rolls + roll; one
// block per depth).
std::vector<uint8_t> count_fragile(const PreparedPlan& p, const PlanRequest& q, const std::vector<uint32_t>& voxels);

// The fragile candidates of out.sweep (out.fragile: `flags` when given,
// else counted; out.fragile_voxel), each scored 0 under every metric.
void mark_fragile(const PreparedPlan& p, const PlanRequest& q, PlanResult& out, std::vector<uint8_t> flags);

// The corridor count of each candidate of `voxels` (voxel * rolls + roll).
std::vector<uint32_t> count_corridor(const PreparedPlan& p, const PlanRequest& q, const std::vector<uint32_t>& voxels);

// The corridor count of every candidate of out.sweep (out.corridor: `counts`
// when given, else counted), each one with a count above 0 scored 0 under
// every metric.
void mark_corridor(const PreparedPlan& p, const PlanRequest& q, PlanResult& out, std::vector<uint32_t> counts);

// The candidate voxels that pass the request's approach cone and reach
// sphere, and how many candidates each filter removed (p.filtered).
void apply_candidate_filters(PreparedPlan& p, const PlanRequest& q);

}  // namespace graspmap::plan_detail
