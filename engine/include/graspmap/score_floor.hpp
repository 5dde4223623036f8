// The score floor: how many collisions settle a candidate's scores.
//
// Every score is clamped to [0, 1], and M1 and the collision factor f only
// fall as collisions grow. Once a candidate's collision count reaches its
// cap (given its region counts), each selected metric's score is +0.0 for
// any larger count and any rays: counting further collisions, or walking the
// jaw rays, cannot change a bit of the map. The fast path then stops
// (probe_fast): most of a hull's candidates put a jaw inside the material,
// and those cost their region rows and a few body rows instead of every
// body row and every ray.
//
// Which metrics have a floor: the thesis formulas of scoring.h
// (gm_metric.gpu_formula), whose score() the ABI says equals the
// formula. M1 is +0 once gm_m1 is; M2 and M5 once the factor f is 0 (their
// other factors are finite and non-negative); M3, M6 and M7 once both are
// (M6's M4 may then be -0.0, and a*(+0) + (1-a)*(-0) is +0). M4 once f is
// 0: its formula then gives +0 or -0 by the sign of its rays' sum, and the
// host stores either as +0 (checked_scores), as it does the +0 of a settled
// candidate's unwalked rays. A metric without a thesis formula (a user's
// plugin) switches the floor off for the whole run.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/metric_set.hpp"

namespace graspmap {

class ScoreFloor {
 public:
  static constexpr uint32_t kNone = UINT32_MAX;  // no cap: count every collision
  ScoreFloor() = default;
  // The floor of `metrics` (all of them floored, or no floor at all).
  explicit ScoreFloor(const std::vector<SelectedMetric>& metrics);
  bool active() const { return active_; }
  // The smallest collision count c such that every selected metric scores
  // +0.0 for every count >= c with these region counts, whatever the rays;
  // kNone when no count does (or the floor is off).
  uint32_t cap(uint32_t region_total, uint32_t region_occupied) const;

 private:
  struct Need {
    bool m1;  // gm_m1 must be 0 (else: the factor f must be 0)
    double reward, penalty;
  };
  uint32_t compute_cap(uint32_t region_total, uint32_t region_occupied) const;  // cap() without its memo
  bool active_ = false;
  uint64_t id_ = 0;  // this floor's needs, for the per-thread memo of cap()
  std::vector<Need> needs_;
};

}  // namespace graspmap
