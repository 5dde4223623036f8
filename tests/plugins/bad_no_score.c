/* Test plugin: a metric descriptor without a score callback. */
#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */

static const gm_metric_api kApi = {sizeof(gm_metric_api), 0, GM_NEEDS_REGION, 0, 0, 0, GM_GPU_NONE};
static const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_METRIC, "test-no-score", "1.0.0",
                                     "a metric that cannot score", &kApi};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
