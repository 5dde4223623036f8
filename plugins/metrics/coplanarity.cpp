// M5, contact coplanarity: the depth profile of each jaw's contacts.
#include "thesis_metric.hpp"

THESIS_METRIC("coplanarity", 5, thesis::kBoxNeeds | GM_NEEDS_RAYS,
              "M5 contact coplanarity of the jaw-ray depths", thesis::penalty,
              thesis::bin_steps, thesis::bin_saturation, thesis::coplanarity_weight)
