#include "graspmap/plan/candidate_filters.hpp"

#include <algorithm>
#include <cmath>

#include "graspmap/io/map_ply.hpp"
#include "graspmap/plan/plan_refused.hpp"
#include "plan_internal.hpp"

namespace graspmap {

double approach_angle_deg(const ApproachCone& cone, const Vec3& n) {
  const double c = dot(normalized(cone.axis), normalized(n));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

namespace plan_detail {

void apply_candidate_filters(PreparedPlan& p, const PlanRequest& q) {
  const CandidateFilters& f = q.filters;
  if (f.empty()) return;
  const Surface& s = p.target.surface;
  std::vector<uint32_t> kept;
  for (uint32_t si : p.candidates) {
    const Vec3& n = s.normals[si];
    const bool out_of_cone = f.cone && !(approach_angle_deg(*f.cone, n) <= f.cone->degrees);
    const Vec3 origin = voxel_centre(s.voxels[si], p.target.leaf) - q.standoff * n;
    const bool out_of_reach = f.reach && !(norm(origin - f.reach->centre) <= f.reach->radius);
    p.filtered.cone += out_of_cone ? q.rolls : 0;
    p.filtered.reach += out_of_reach ? q.rolls : 0;
    if (out_of_cone || out_of_reach) {
      p.filtered.either += q.rolls;
      p.filtered_voxels.push_back(si);
      p.filtered_by.push_back(
          uint8_t((out_of_cone ? io::kFilteredByCone : 0) | (out_of_reach ? io::kFilteredByReach : 0)));
    } else {
      kept.push_back(si);
    }
  }
  if (kept.empty()) throw PlanRefused(PlanRefused::Reason::NoCandidateAfterFilters);
  p.candidates = std::move(kept);
}

}  // namespace plan_detail

}  // namespace graspmap
