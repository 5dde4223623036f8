// Re-grasp routes: a walking or re-grasping arm moves from grasp to grasp
// across the hull. The nodes are the map's good grasps: every candidate of
// the map with score >= score_min (and above 0), suppressed greedily within
// the map's nms radius exactly as a plan's best grasps are (best_grasps,
// spec section 7), but with no top-K cut, so that they cover the whole
// surface one per suppression disc. Two grasps are joined when their
// origins lie within [step_min, step_max] of each other (to a relative
// rounding of 1e-9). The route is the
// fewest steps from the grasp nearest `start` to the grasp nearest `goal`;
// among those, the one whose weakest grasp scores highest; among those,
// walking back from the goal, each step's grasp is the best ranked that
// still allows that weakest score.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/sweep.hpp"

namespace graspmap {

// A map as a plan writes it (map.ply): every candidate's score, voxel v
// roll k at v*rolls + k, and what its poses were built with.
struct RouteMap {
  double leaf = 0;
  uint32_t rolls = 0;
  double standoff = 0, nms_radius = 0;
  std::vector<Index3> voxels;
  std::vector<Vec3> normals;
  std::vector<double> roll_scores;
};

struct RouteRequest {
  Vec3 start, goal;
  double step_max = 0, step_min = 0, score_min = 0;
};

struct RouteResult {
  std::vector<Grasp> nodes;     // the good grasps, best first (Grasp::surface_index: the map's voxel)
  uint32_t start_node = 0, goal_node = 0;  // nearest the start and the goal (ties: the better ranked)
  std::vector<uint32_t> route;  // nodes from start to goal; empty: no route (or no node)
  double weakest_score = 0;     // the lowest score on the route
  // No route: the smallest step_max that would give one (the bottleneck of
  // the minimum spanning tree path, over pairs at least step_min apart);
  // infinite when no step_max would.
  double gap = 0;
};

// The route over map `m`; nodes empty when no grasp passes score_min.
RouteResult plan_route(const RouteMap& m, const RouteRequest& q);

}  // namespace graspmap
