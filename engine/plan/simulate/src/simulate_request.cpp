#include "graspmap/plan/simulate.hpp"

namespace graspmap {

SimulateRequest simulate_request_of(PlanRequest plan, const std::vector<std::string>& trial_params,
                                    std::string candidates, uint64_t seed) {
  SimulateRequest q;
  q.plan = std::move(plan);
  q.candidates = std::move(candidates);
  q.seed = seed;
  for (const std::string& a : trial_params) q.protocol.set_assignment(a);
  // The plan's mass and density are the protocol's; a trial parameter of
  // either stands where the plan's request gives none.
  if (!q.plan.mass && q.protocol.mass) q.plan.mass = q.protocol.mass;
  if (q.plan.density == PlanRequest{}.density) q.plan.density = q.protocol.density;
  return q;
}

}  // namespace graspmap
