// --approach-clearance: the corridor count of every candidate of a sweep,
// each candidate with a count above 0 scored 0 under every metric.
#include "graspmap/corridor.hpp"
#include "plan_internal.hpp"

namespace graspmap::plan_detail {

std::vector<uint32_t> count_corridor(const PreparedPlan& p, const PlanRequest& q, const std::vector<uint32_t>& voxels) {
  const CorridorCount how = q.backend == PlanBackend::Reference ? CorridorCount::BruteForce : CorridorCount::Spans;
  return corridor_counts(p.target.grid, p.target.surface, p.gripper, q.approach_clearance, voxels, q.rolls,
                         q.standoff, q.threads, how);
}

void mark_corridor(const PreparedPlan& p, const PlanRequest& q, PlanResult& out, std::vector<uint32_t> counts) {
  out.corridor = counts.empty() ? count_corridor(p, q, out.sweep.voxels) : std::move(counts);
  for (std::vector<double>& scores : out.sweep.scores)
    for (size_t c = 0; c < scores.size(); ++c)
      if (out.corridor[c] > 0) scores[c] = 0.0;
}

}  // namespace graspmap::plan_detail
