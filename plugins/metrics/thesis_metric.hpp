// Shared pieces of the seven thesis metrics (spec section 6). Each metric is
// its own plugin file that includes this header and defines its descriptor;
// the formulas themselves live in graspmap/scoring.h, shared with every path.
#pragma once

#include <cstdio>
#include <exception>

#include "graspmap/plugin_abi.h"
#include "graspmap/scoring.h"

namespace thesis {

// The flat parameter namespace of spec section 6, one definition each.
constexpr uint32_t kPos = GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE;  // > 0
constexpr uint32_t kNonNeg = GM_PARAM_HAS_MIN;                        // >= 0
constexpr uint32_t kUnit = GM_PARAM_HAS_MIN | GM_PARAM_HAS_MAX;       // [0, 1]

constexpr gm_param_info reward{"reward", 1, 0, 0, kPos, "M1 reward per occupied region voxel"};
constexpr gm_param_info penalty{"penalty", 10, 0, 0, kNonNeg, "penalty per colliding body voxel (M1 and f)"};
constexpr gm_param_info normal_weight{"normal_weight", 0.5, 0, 1, kUnit, "M2 weight of the mean-angle term"};
constexpr gm_param_info angle_saturation{"angle_saturation", 10, 0, 0, kPos, "M2 spread saturation, degrees"};
constexpr gm_param_info zero_crossing{"zero_crossing", 45, 0, 90,
                                      GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE | GM_PARAM_HAS_MAX,
                                      "M4 angle scoring zero, degrees"};
constexpr gm_param_info bin_steps{"bin_steps", 100, 1, 0, GM_PARAM_HAS_MIN | GM_PARAM_INTEGER,
                                  "M5 number of depth bins"};
constexpr gm_param_info bin_saturation{"bin_saturation", 5, 0, 0, kPos, "M5 spread saturation, bins"};
constexpr gm_param_info coplanarity_weight{"coplanarity_weight", 0.5, 0, 1, kUnit,
                                           "M5 weight of the mean-median term"};
constexpr gm_param_info m1_weight{"m1_weight", 0.5, 0, 1, kUnit, "composite weight a of M1"};

constexpr uint32_t kBoxNeeds = GM_NEEDS_REGION | GM_NEEDS_BODY;

// Runs `one(params, ctx, probes, scratch)` over a batch; no exception crosses
// the C boundary.
template <class F>
int score_batch(F one, const double* params, const gm_metric_context* ctx, const gm_probes* probes,
                size_t count, double* scores, double* scratch, char* err, size_t err_len) {
  try {
    for (size_t c = 0; c < count; ++c) scores[c] = one(params, ctx, &probes[c], scratch);
    return GM_OK;
  } catch (const std::exception& e) {
    if (err && err_len) std::snprintf(err, err_len, "%s", e.what());
    return GM_ERROR;
  }
}

}  // namespace thesis

// Defines the plugin's entry point for thesis metric ID with these
// parameters (in gm_thesis_score's order): the score is scoring.h's
// gm_thesis_score(ID, ...), which the cuda backend evaluates on the GPU too
// (gpu_formula = ID).
#define THESIS_METRIC(NAME, ID, NEEDS, DESCRIPTION, ...)                                           \
  namespace {                                                                                      \
  const gm_param_info kParams[] = {__VA_ARGS__};                                                   \
  double one(const double* p, const gm_metric_context* ctx, const gm_probes* pr, double* scratch) { \
    return gm_thesis_score(ID, p, ctx, pr, scratch);                                               \
  }                                                                                                \
  int score(const double* p, const gm_metric_context* ctx, const gm_probes* pr, size_t n,          \
            double* out, double* scratch, char* err, size_t len) {                                 \
    return thesis::score_batch(one, p, ctx, pr, n, out, scratch, err, len);                        \
  }                                                                                                \
  const gm_metric_api kApi = {sizeof(gm_metric_api), ID, NEEDS,                                    \
                              uint32_t(sizeof kParams / sizeof kParams[0]), kParams, score, ID};   \
  const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_METRIC, NAME, "1.0.0", DESCRIPTION, &kApi}; \
  }                                                                                                \
  extern "C" GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
