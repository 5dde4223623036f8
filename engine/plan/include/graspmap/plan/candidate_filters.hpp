// Where the chaser can reach: filters that keep a plan's candidate voxels
// (every roll of a voxel shares its approach direction and its origin)
// before they are scored. A removed candidate is not scored and is not in
// the map; the counts say how many there were.
#pragma once

#include <cstdint>
#include <optional>

#include "graspmap/core/geometry.hpp"

namespace graspmap {

// Keeps candidates whose approach direction (frame y, the inward normal)
// lies within `degrees` of `axis` (any length above 0).
struct ApproachCone {
  Vec3 axis;
  double degrees = 180;
};

// Keeps candidates whose origin (the voxel centre backed off by the
// standoff) lies within `radius` of `centre` (metres).
struct ReachSphere {
  Vec3 centre;
  double radius = 0;
};

struct CandidateFilters {
  std::optional<ApproachCone> cone;
  std::optional<ReachSphere> reach;
  bool empty() const { return !cone && !reach; }
};

// Candidates (voxel x roll) removed: by each filter (a candidate outside
// both counts in both) and by either.
struct FilterCounts {
  uint64_t cone = 0, reach = 0, either = 0;
};

// The angle in degrees between approach direction n and the cone's axis.
double approach_angle_deg(const ApproachCone& cone, const Vec3& n);

}  // namespace graspmap
