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

// Every roll of a one-voxel sweep, in roll order, ranked by score.
std::vector<RankedGrasp> ranked_rolls(const PreparedPlan& p, const SweepResult& r, const std::vector<double>& scores,
                                      double standoff);

// The best grasps of a sweep, best first, suppressed within p.nms_radius.
std::vector<RankedGrasp> best_ranked(const PreparedPlan& p, const PlanRequest& q, const SweepResult& r,
                                     const std::vector<double>& scores);

}  // namespace graspmap::plan_detail
