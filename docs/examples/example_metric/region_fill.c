/* region-fill: an example graspmap metric plugin.
 *
 * Scores a grasp by how much of the region between the jaws the target fills,
 *
 *     score = clamp01((region_occupied / region_total) / fill_target)
 *
 * so that with the default fill_target = 1 the score is the occupied share
 * of the region, and with fill_target = 0.5 a half-filled region already
 * scores 1. Only the region probe is asked for (GM_NEEDS_REGION): the engine
 * then casts no jaw rays and checks no collisions for this metric.
 *
 * Plain C, no state: score() is called concurrently from every worker thread.
 */
#include <stdio.h>

#include "graspmap/plugin_abi.h"
#include "graspmap/scoring.h"

/* The metric's one parameter: 0 < fill_target <= 1. The host validates
 * `--param fill_target=VALUE` against these flags before any scoring. */
static const gm_param_info region_fill_params[] = {
    {"fill_target", 1.0, 0.0, 1.0, GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE | GM_PARAM_HAS_MAX,
     "occupied share of the region that scores 1"},
};

static int region_fill_score(const double* params, const gm_metric_context* ctx,
                             const gm_probes* probes, size_t count, double* scores,
                             double* scratch, char* err, size_t err_len) {
  const double fill_target = params[0]; /* in the order of region_fill_params */
  size_t c;
  (void)scratch;
  if (ctx == NULL || probes == NULL || scores == NULL) {
    /* Errors are one line into the caller's buffer, never an abort. */
    if (err != NULL && err_len > 0) snprintf(err, err_len, "region-fill: called without probes");
    return GM_ERROR;
  }
  for (c = 0; c < count; ++c) {
    const gm_probes* p = &probes[c];
    double share = p->region_total ? (double)p->region_occupied / (double)p->region_total : 0.0;
    scores[c] = gm_clamp01(share / fill_target);
  }
  return GM_OK;
}

static const gm_metric_api region_fill_api = {
    sizeof(gm_metric_api), /* struct_size */
    0,                     /* id: not one of the thesis metrics 1..7 */
    GM_NEEDS_REGION,       /* needs */
    1,                     /* param_count */
    region_fill_params,    /* params */
    region_fill_score,     /* score */
    GM_GPU_NONE,           /* gpu_formula: not one of scoring.h's device formulas, so --backend
                              cuda scores it on the CPU from the GPU's probes */
};

static const gm_plugin_info region_fill_info = {
    GM_ABI_VERSION, /* the host refuses any other value */
    GM_KIND_METRIC,
    "region-fill", /* --metric region-fill */
    "1.0.0",
    "occupied share of the region between the jaws, saturating at fill_target",
    &region_fill_api,
};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &region_fill_info; }
