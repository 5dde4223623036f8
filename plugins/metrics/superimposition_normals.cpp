// M3 = a*M1 + (1-a)*M2.
#include "thesis_metric.hpp"

static double one(const double* p, const gm_metric_context*, const gm_probes* pr, double*) {
  return gm_composite(p[4], gm_m1(pr, p[0], p[1]), gm_m2(pr, p[1], p[2], p[3]));
}

THESIS_METRIC("superimposition+normals", 3, thesis::kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS,
              "M3 superimposition + contact normals", one, thesis::reward, thesis::penalty,
              thesis::normal_weight, thesis::angle_saturation, thesis::m1_weight)
