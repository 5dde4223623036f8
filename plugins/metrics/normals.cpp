// M2, contact-normal histogram: jaw contacts square to the closing direction.
#include "thesis_metric.hpp"

static double one(const double* p, const gm_metric_context*, const gm_probes* pr, double*) {
  return gm_m2(pr, p[0], p[1], p[2]);
}

THESIS_METRIC("normals", 2, thesis::kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS,
              "M2 contact-normal histogram of the jaw-ray hits", one, thesis::penalty,
              thesis::normal_weight, thesis::angle_saturation)
