// The eight integer terms the probes measure for one candidate, as the
// outputs keep them (spec section 4).
#pragma once

#include <array>
#include <cstdint>

#include "graspmap/plugin_abi.h"

namespace graspmap {

// Integer terms of a candidate without the ray array (what outputs keep,
// and what the cuda backend copies back).
struct ProbeTerms {
  uint32_t region_total = 0, region_occupied = 0, collisions = 0, rays = 0;
  uint32_t hits = 0, hits_left = 0, hits_right = 0, hits_with_normal = 0;
  bool operator==(const ProbeTerms& o) const {
    return region_total == o.region_total && region_occupied == o.region_occupied &&
           collisions == o.collisions && rays == o.rays && hits == o.hits && hits_left == o.hits_left &&
           hits_right == o.hits_right && hits_with_normal == o.hits_with_normal;
  }
};

// The eight terms of a candidate with their names (the keys of grasps.json
// `terms`, the columns of grasps.csv) and GM_TERM_* bits, in gm_probes' order.
struct TermField {
  const char* name;
  uint32_t bit;
  uint32_t value;
};
std::array<TermField, 8> term_fields(const ProbeTerms& t);

}  // namespace graspmap
