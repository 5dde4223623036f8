// M6 = a*M1 + (1-a)*M4.
#include "thesis_metric.hpp"

THESIS_METRIC("superimposition+antipodal", 6, thesis::kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS,
              "M6 superimposition + antipodal rays", thesis::reward, thesis::penalty,
              thesis::zero_crossing, thesis::m1_weight)
