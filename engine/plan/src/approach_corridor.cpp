// --approach-clearance: the corridor count of every candidate of a sweep,
// each candidate with a count above 0 scored 0 under every metric.
#include "graspmap/corridor.hpp"
#include "plan_internal.hpp"

namespace graspmap::plan_detail {

void mark_corridor(const PreparedPlan& p, const PlanRequest& q, PlanResult& out) {
  const SweepResult& r = out.sweep;
  const CorridorCount how = q.backend == PlanBackend::Reference ? CorridorCount::BruteForce : CorridorCount::Spans;
  out.corridor = corridor_counts(p.target.grid, p.target.surface, p.gripper, q.approach_clearance, r.voxels, r.rolls,
                                 q.standoff, q.threads, how);
  for (std::vector<double>& scores : out.sweep.scores)
    for (size_t c = 0; c < scores.size(); ++c)
      if (out.corridor[c] > 0) scores[c] = 0.0;
}

}  // namespace graspmap::plan_detail
