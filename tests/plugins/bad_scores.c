/* Test plugins: metrics whose scores break the ABI's [0, 1] rule, which the
 * host must refuse with the metric, the value and the candidate
 * (tests/unit/test_hostile_numbers.cpp). GM_TEST_CASE 1 returns NaN, 2
 * returns 1.5, for the candidates whose region holds an occupied voxel (0
 * for the others), so that the refused candidate is not simply the first. */
#include <math.h>

#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */

#if GM_TEST_CASE == 1
#define BAD_VALUE ((double)NAN)
#define BAD_NAME "test-nan-score"
#else
#define BAD_VALUE 1.5
#define BAD_NAME "test-high-score"
#endif

static int score(const double* params, const gm_metric_context* ctx, const gm_probes* probes,
                 size_t count, double* scores, double* scratch, char* err, size_t err_len) {
  (void)params;
  (void)ctx;
  (void)scratch;
  (void)err;
  (void)err_len;
  for (size_t c = 0; c < count; ++c) scores[c] = probes[c].region_occupied > 0 ? BAD_VALUE : 0.0;
  return GM_OK;
}

static const gm_metric_api kApi = {sizeof(gm_metric_api), 0, GM_NEEDS_REGION, 0, 0, score, GM_GPU_NONE};
static const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_METRIC, BAD_NAME, "0.0.1",
                                     "test metric: a score outside [0, 1]", &kApi};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
