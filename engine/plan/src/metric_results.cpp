#include <algorithm>

#include "graspmap/pose.hpp"
#include "plan_internal.hpp"

namespace graspmap::plan_detail {

// Every roll of the one voxel, in roll order, ranked by score (ties: the
// lower roll first).
std::vector<RankedGrasp> ranked_rolls(const PreparedPlan& p, const SweepResult& r, size_t m) {
  const std::vector<double>& scores = r.scores[m];
  std::vector<uint32_t> order(r.rolls);
  for (uint32_t k = 0; k < r.rolls; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return scores[a] > scores[b] || (scores[a] == scores[b] && a < b);
  });
  std::vector<RankedGrasp> g(r.rolls);
  for (uint32_t q = 0; q < r.rolls; ++q) g[order[q]].rank = q + 1;
  const uint32_t si = r.voxels.at(0);
  const Vec3 c = voxel_centre(p.target.surface.voxels[si], p.target.leaf);
  for (uint32_t k = 0; k < r.rolls; ++k) {
    g[k].candidate = k;
    g[k].surface_index = si;
    g[k].roll = k;
    g[k].score = scores[k];
    g[k].standoff = r.standoff_of(m, k);
    g[k].frame = candidate_frame(c, p.target.surface.normals[si], g[k].standoff, k, r.rolls);
  }
  return g;
}

std::vector<RankedGrasp> best_ranked(const PreparedPlan& p, const PlanRequest& q, const SweepResult& r, size_t m) {
  std::vector<RankedGrasp> out;
  for (const Grasp& g :
       best_grasps(r, r.scores[m], p.target.surface, p.target.leaf, q.standoff, q.top, p.nms_radius, m)) {
    RankedGrasp x;
    static_cast<Grasp&>(x) = g;
    x.rank = uint32_t(out.size() + 1);
    out.push_back(x);
  }
  return out;
}

}  // namespace graspmap::plan_detail
