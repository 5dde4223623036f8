// M3 = a*M1 + (1-a)*M2.
#include "thesis_metric.hpp"

THESIS_METRIC("superimposition+normals", 3, thesis::kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS,
              "M3 superimposition + contact normals", thesis::reward, thesis::penalty,
              thesis::normal_weight, thesis::angle_saturation, thesis::m1_weight)
