// M7 = a*M1 + (1-a)*M5: the thesis's best performer and the default metric.
#include "thesis_metric.hpp"

static double one(const double* p, const gm_metric_context* c, const gm_probes* pr, double* s) {
  return gm_composite(p[5], gm_m1(pr, p[0], p[1]), gm_m5(pr, c->width, p[1], p[2], p[3], p[4], s));
}

THESIS_METRIC("superimposition+coplanarity", 7, thesis::kBoxNeeds | GM_NEEDS_RAYS,
              "M7 superimposition + contact coplanarity (default)", one, thesis::reward,
              thesis::penalty, thesis::bin_steps, thesis::bin_saturation,
              thesis::coplanarity_weight, thesis::m1_weight)
