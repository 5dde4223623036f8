// M6 = a*M1 + (1-a)*M4.
#include "thesis_metric.hpp"

static double one(const double* p, const gm_metric_context*, const gm_probes* pr, double*) {
  return gm_composite(p[3], gm_m1(pr, p[0], p[1]), gm_m4(pr, p[1], p[2]));
}

THESIS_METRIC("superimposition+antipodal", 6, thesis::kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS,
              "M6 superimposition + antipodal rays", one, thesis::reward, thesis::penalty,
              thesis::zero_crossing, thesis::m1_weight)
