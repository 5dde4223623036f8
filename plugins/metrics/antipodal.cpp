// M4, antipodal rays: each hit scores how square its contact is to the jaw.
#include "thesis_metric.hpp"

static double one(const double* p, const gm_metric_context*, const gm_probes* pr, double*) {
  return gm_m4(pr, p[0], p[1]);
}

THESIS_METRIC("antipodal", 4, thesis::kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS,
              "M4 antipodal jaw rays", one, thesis::penalty, thesis::zero_crossing)
