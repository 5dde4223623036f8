// M7 = a*M1 + (1-a)*M5: the thesis's best performer and the default metric.
#include "thesis_metric.hpp"

THESIS_METRIC("superimposition+coplanarity", 7, thesis::kBoxNeeds | GM_NEEDS_RAYS,
              "M7 superimposition + contact coplanarity (default)", thesis::reward,
              thesis::penalty, thesis::bin_steps, thesis::bin_saturation,
              thesis::coplanarity_weight, thesis::m1_weight)
