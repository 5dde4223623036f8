// Test plugin: a valid metric that reuses the built-in name "superimposition"
// (and its number 1). Whichever is found first wins; the other is reported.
#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */
#include "graspmap/scoring.h"

namespace {

const gm_param_info kParams[] = {
    {"reward", 1, 0, 0, GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE, "M1 reward"},
    {"penalty", 10, 0, 0, GM_PARAM_HAS_MIN, "M1 penalty"},
};

int score(const double* p, const gm_metric_context*, const gm_probes* probes, size_t count,
          double* scores, double*, char*, size_t) {
  for (size_t c = 0; c < count; ++c) scores[c] = gm_m1(&probes[c], p[0], p[1]);
  return GM_OK;
}

const gm_metric_api kApi = {sizeof(gm_metric_api), 1, GM_NEEDS_REGION | GM_NEEDS_BODY, 2, kParams, score,
                            GM_GPU_NONE};
const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_METRIC, "superimposition", "9.9.9-test",
                              "test override of the built-in M1", &kApi};

}  // namespace

extern "C" GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
