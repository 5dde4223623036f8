/* Test plugin of ABI 2: one library registering two metrics through the
 * host's registrar (tests/unit/test_plugin_abi.cpp checks their scores by
 * hand). test-fill scores the occupied share of the region; test-clear the
 * free share, times its clear_weight. */
#include "graspmap/plugin_abi.h"

static double occupied_share(const gm_probes* p) {
  return p->region_total ? (double)p->region_occupied / (double)p->region_total : 0.0;
}

static int score_fill(const gm_score_args* a) {
  size_t c;
  for (c = 0; c < a->count; ++c) a->scores[c] = occupied_share(&a->probes[c]);
  return GM_OK;
}

static int score_clear(const gm_score_args* a) {
  size_t c;
  for (c = 0; c < a->count; ++c) a->scores[c] = a->params[0] * (1.0 - occupied_share(&a->probes[c]));
  return GM_OK;
}

static const gm_param_info kClearParams[] = {
    {"clear_weight", 1.0, 0.0, 1.0, GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE | GM_PARAM_HAS_MAX,
     "multiplies the free share"},
};

static const gm_metric kFill = {sizeof(gm_metric), "test-fill", "test metric: occupied share of the region", 0,
                                GM_NEEDS_REGION, 0, 0, score_fill, GM_GPU_NONE, 0, 0};
static const gm_metric kClear = {sizeof(gm_metric), "test-clear", "test metric: weighted free share of the region",
                                 0, GM_NEEDS_REGION, 1, kClearParams, score_clear, GM_GPU_NONE, 0, 0};

static int register_metrics(const gm_registrar* r) {
  if (r->add_metric(r->host, &kFill) != GM_OK) return GM_ERROR;
  return r->add_metric(r->host, &kClear);
}

static const gm_plugin_library_info kLibrary = {GM_ABI_VERSION, "test-two-metrics", "2.0.0", register_metrics};

GM_PLUGIN_EXPORT const gm_plugin_library_info* graspmap_plugin_info(void) { return &kLibrary; }

/* The manifest variants (tests/unit/test_plugin_on_demand.cpp): one that
 * lists what the library registers, one that leaves test-clear out. */
#if defined(GM_TEST_MANIFEST_RIGHT)
GM_PLUGIN_MANIFEST(GM_MANIFEST_METRIC("test-fill", 0) GM_MANIFEST_METRIC("test-clear", 0));
#elif defined(GM_TEST_MANIFEST_WRONG)
GM_PLUGIN_MANIFEST(GM_MANIFEST_METRIC("test-fill", 0));
#endif
