// Shared pieces of the seven thesis metrics (spec section 6), which thesis.cpp
// registers from one library: their parameters and their
// score callback. The formulas themselves live in graspmap/scoring.h, shared
// with every path.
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

// The batch loop is compiled for the baseline x86-64 and for x86-64-v3,
// picked at load time (GCC function multiversioning): gm_depth_bin's floors
// are then an instruction instead of a libm call. The same value (floor is
// exact), and with -ffp-contract=off every other operation stays as written.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define THESIS_SCORE_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define THESIS_SCORE_CLONES
#endif

// Scores a batch with thesis formula ID (scoring.h's gm_thesis_score, which
// the cuda backend evaluates on the GPU too); no exception crosses the C
// boundary.
template <uint32_t ID>
THESIS_SCORE_CLONES int score(const gm_score_args* a) {
  try {
    for (size_t c = 0; c < a->count; ++c) a->scores[c] = gm_thesis_score(ID, a->params, a->ctx, &a->probes[c], a->scratch);
    return GM_OK;
  } catch (const std::exception& e) {
    if (a->err && a->err_len) std::snprintf(a->err, a->err_len, "%s", e.what());
    return GM_ERROR;
  }
}

}  // namespace thesis
