// M1, voxel superimposition: occupied share of the region minus collisions.
#include "thesis_metric.hpp"

static double one(const double* p, const gm_metric_context*, const gm_probes* pr, double*) {
  return gm_m1(pr, p[0], p[1]);
}

THESIS_METRIC("superimposition", 1, thesis::kBoxNeeds,
              "M1 voxel superimposition (reward occupied region voxels, penalise collisions)", one,
              thesis::reward, thesis::penalty)
