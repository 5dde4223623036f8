/* region-fill and region-void: an example graspmap plugin library that
 * registers two metrics (ABI 2, docs/plugin-abi.md).
 *
 * region-fill scores a grasp by how much of the region between the jaws the
 * target fills,
 *
 *     score = clamp01((region_occupied / region_total) / fill_target)
 *
 * so that with the default fill_target = 1 the score is the occupied share
 * of the region, and with fill_target = 0.5 a half-filled region already
 * scores 1. region-void scores the free share, 1 - region_occupied /
 * region_total. Both ask only for the region probe (GM_NEEDS_REGION): the
 * engine then casts no jaw rays and checks no collisions for them.
 *
 * Plain C, no state: score() is called concurrently from every worker thread.
 */
#include <stdio.h>

#include "graspmap/plugin_abi.h"
#include "graspmap/scoring.h"

static double occupied_share(const gm_probes* p) {
  return p->region_total ? (double)p->region_occupied / (double)p->region_total : 0.0;
}

/* Errors are one line into the caller's buffer, never an abort. */
static int refuse_without_probes(const gm_score_args* a, const char* name) {
  if (a->err != NULL && a->err_len > 0) snprintf(a->err, a->err_len, "%s: called without probes", name);
  return GM_ERROR;
}

/* region-fill's one parameter: 0 < fill_target <= 1. The host validates
 * `--param fill_target=VALUE` against these flags before any scoring. */
static const gm_param_info region_fill_params[] = {
    {"fill_target", 1.0, 0.0, 1.0, GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE | GM_PARAM_HAS_MAX,
     "occupied share of the region that scores 1"},
};

static int region_fill_score(const gm_score_args* a) {
  const double fill_target = a->params[0]; /* in the order of region_fill_params */
  size_t c;
  if (a->probes == NULL || a->scores == NULL) return refuse_without_probes(a, "region-fill");
  for (c = 0; c < a->count; ++c) a->scores[c] = gm_clamp01(occupied_share(&a->probes[c]) / fill_target);
  return GM_OK;
}

static int region_void_score(const gm_score_args* a) {
  size_t c;
  if (a->probes == NULL || a->scores == NULL) return refuse_without_probes(a, "region-void");
  for (c = 0; c < a->count; ++c) a->scores[c] = 1.0 - occupied_share(&a->probes[c]);
  return GM_OK;
}

static const gm_metric region_fill = {
    sizeof(gm_metric), /* struct_size: the host reads no field past it */
    "region-fill",     /* --metric region-fill */
    "occupied share of the region between the jaws, saturating at fill_target",
    0,                 /* id: not one of the thesis metrics 1..7 */
    GM_NEEDS_REGION,   /* needs */
    1,                 /* param_count */
    region_fill_params,
    region_fill_score,
    GM_GPU_NONE,       /* gpu_formula: not one of scoring.h's device formulas, so --backend
                          cuda scores it on the CPU from the GPU's probes */
    0, NULL,           /* term_count, term_names: no terms of its own */
};

static const gm_metric region_void = {
    sizeof(gm_metric), "region-void", "free share of the region between the jaws", 0, GM_NEEDS_REGION,
    0, NULL, region_void_score, GM_GPU_NONE, 0, NULL,
};

/* Called once by the host at load time; any number of add_* calls. */
static int register_region_metrics(const gm_registrar* r) {
  if (r->add_metric(r->host, &region_fill) != GM_OK) return GM_ERROR;
  return r->add_metric(r->host, &region_void);
}

static const gm_plugin_library_info region_metrics_library = {
    GM_ABI_VERSION, /* the host reads this first and refuses a version it does not speak */
    "region-metrics",
    "1.0.0",
    register_region_metrics,
};

GM_PLUGIN_EXPORT const gm_plugin_library_info* graspmap_plugin_info(void) { return &region_metrics_library; }
