// M2, contact-normal histogram: jaw contacts square to the closing direction.
#include "thesis_metric.hpp"

THESIS_METRIC("normals", 2, thesis::kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS,
              "M2 contact-normal histogram of the jaw-ray hits", thesis::penalty,
              thesis::normal_weight, thesis::angle_saturation)
