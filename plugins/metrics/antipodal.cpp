// M4, antipodal rays: each hit scores how square its contact is to the jaw.
#include "thesis_metric.hpp"

THESIS_METRIC("antipodal", 4, thesis::kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS,
              "M4 antipodal jaw rays", thesis::penalty, thesis::zero_crossing)
