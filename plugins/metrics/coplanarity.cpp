// M5, contact coplanarity: the depth profile of each jaw's contacts.
#include "thesis_metric.hpp"

static double one(const double* p, const gm_metric_context* c, const gm_probes* pr, double* s) {
  return gm_m5(pr, c->width, p[0], p[1], p[2], p[3], s);
}

THESIS_METRIC("coplanarity", 5, thesis::kBoxNeeds | GM_NEEDS_RAYS,
              "M5 contact coplanarity of the jaw-ray depths", one, thesis::penalty,
              thesis::bin_steps, thesis::bin_saturation, thesis::coplanarity_weight)
