// M1, voxel superimposition: occupied share of the region minus collisions.
#include "thesis_metric.hpp"

THESIS_METRIC("superimposition", 1, thesis::kBoxNeeds,
              "M1 voxel superimposition (reward occupied region voxels, penalise collisions)",
              thesis::reward, thesis::penalty)
