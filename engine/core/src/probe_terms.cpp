#include "graspmap/core/probe_terms.hpp"

namespace graspmap {

std::array<TermField, 8> term_fields(const ProbeTerms& t) {
  return {{{"region_total", GM_TERM_REGION_TOTAL, t.region_total},
           {"region_occupied", GM_TERM_REGION_OCCUPIED, t.region_occupied},
           {"collisions", GM_TERM_COLLISIONS, t.collisions},
           {"rays", GM_TERM_RAYS, t.rays},
           {"hits", GM_TERM_HITS, t.hits},
           {"hits_left", GM_TERM_HITS_LEFT, t.hits_left},
           {"hits_right", GM_TERM_HITS_RIGHT, t.hits_right},
           {"hits_with_normal", GM_TERM_HITS_WITH_NORMAL, t.hits_with_normal}}};
}

}  // namespace graspmap
