/* Test metric of the MPI test (tests/unit/test_mpi.cpp): scores the occupied
 * share of the region, except on the rank named by GMTEST_FAIL_ON_RANK (Open
 * MPI's OMPI_COMM_WORLD_RANK), where it fails: an error on one rank only. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */
#include "graspmap/scoring.h"

static int score(const double* params, const gm_metric_context* ctx, const gm_probes* probes,
                 size_t count, double* scores, double* scratch, char* err, size_t err_len) {
  (void)params;
  (void)ctx;
  (void)scratch;
  const char* want = getenv("GMTEST_FAIL_ON_RANK");
  const char* rank = getenv("OMPI_COMM_WORLD_RANK");
  if (want && rank && strcmp(want, rank) == 0) {
    snprintf(err, err_len, "injected failure on rank %s", rank);
    return GM_ERROR;
  }
  for (size_t c = 0; c < count; ++c) {
    const gm_probes* p = &probes[c];
    scores[c] = p->region_total ? gm_clamp01((double)p->region_occupied / (double)p->region_total) : 0.0;
  }
  return GM_OK;
}

static const gm_metric_api kApi = {sizeof(gm_metric_api), 0, GM_NEEDS_REGION, 0, NULL, score, GM_GPU_NONE};
static const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_METRIC, "test-fail-on-rank", "0.0.1",
                                     "test metric: fails on the rank GMTEST_FAIL_ON_RANK", &kApi};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
