/* Test plugin: a valid extra metric with a new name and no thesis number. */
#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */
#include "graspmap/scoring.h"

static const gm_param_info kParams[] = {
    {"extra_scale", 1.0, 0.0, 10.0, GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE | GM_PARAM_HAS_MAX,
     "multiplies the occupied share"},
};

static int score(const double* params, const gm_metric_context* ctx, const gm_probes* probes,
                 size_t count, double* scores, double* scratch, char* err, size_t err_len) {
  (void)ctx;
  (void)scratch;
  (void)err;
  (void)err_len;
  for (size_t c = 0; c < count; ++c) {
    const gm_probes* p = &probes[c];
    scores[c] = p->region_total ? gm_clamp01(params[0] * (double)p->region_occupied / (double)p->region_total)
                                : 0.0;
  }
  return GM_OK;
}

static const gm_metric_api kApi = {sizeof(gm_metric_api), 0, GM_NEEDS_REGION, 1, kParams, score,
                                   GM_GPU_NONE};
static const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_METRIC, "test-extra", "0.0.1",
                                     "test metric: scaled occupied share of the region", &kApi};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
