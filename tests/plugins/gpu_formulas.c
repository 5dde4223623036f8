/* Test plugins for the GPU declaration (gm_metric_api.gpu_formula), one
 * per build of this file (-DGM_TEST_CASE=N):
 *   1 test-gpu-m1: an M1 clone that declares GM_GPU_THESIS_M1 (accepted, on the GPU)
 *   2 test-gpu-bad-formula: declares formula 9 (refused)
 *   3 test-gpu-bad-params: declares M7 with 2 parameters (refused)
 *   4 test-gpu-old-table: a table that ends at `score`, as before the field,
 *     with garbage after it (accepted, CPU-only) */
#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */
#include "graspmap/scoring.h"

static const gm_param_info kParams[] = {
    {"reward", 1, 0, 0, GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE, "M1 reward"},
    {"penalty", 10, 0, 0, GM_PARAM_HAS_MIN, "M1 penalty"},
};

static int score(const double* p, const gm_metric_context* ctx, const gm_probes* probes, size_t count,
                 double* scores, double* scratch, char* err, size_t err_len) {
  (void)ctx;
  (void)scratch;
  (void)err;
  (void)err_len;
  for (size_t c = 0; c < count; ++c) scores[c] = gm_m1(&probes[c], p[0], p[1]);
  return GM_OK;
}

#if GM_TEST_CASE == 1
#define NAME "test-gpu-m1"
#define SIZE sizeof(gm_metric_api)
#define FORMULA GM_GPU_THESIS_M1
#elif GM_TEST_CASE == 2
#define NAME "test-gpu-bad-formula"
#define SIZE sizeof(gm_metric_api)
#define FORMULA 9
#elif GM_TEST_CASE == 3
#define NAME "test-gpu-bad-params"
#define SIZE sizeof(gm_metric_api)
#define FORMULA GM_GPU_THESIS_M7
#else
#define NAME "test-gpu-old-table"
#define SIZE GM_METRIC_API_MIN_SIZE
#define FORMULA 12345 /* past struct_size: must never be read */
#endif

static const gm_metric_api kApi = {SIZE, 0, GM_NEEDS_REGION | GM_NEEDS_BODY, 2, kParams, score, FORMULA};
static const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_METRIC, NAME, "0.0.1", "test metric: M1 clone", &kApi};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
