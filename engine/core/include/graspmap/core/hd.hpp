// Code shared by the CPU and the CUDA backend (spec section 7: one copy of
// every expression that decides a probe term or a score).
//
// GM_HD (graspmap/abi/hd.h, shared with the C formulas of scoring.h) marks a
// function for both the host and the device when nvcc compiles it, and is
// empty for the host compiler, so that the same header compiles into the CPU
// path (and its tests, which CI runs) and into the GPU kernels; GM_HD_INLINE
// also forces it inline.
// Device code is built with --fmad=false and IEEE division and square root
// (nvcc's defaults without --use_fast_math): +, -, *, /, sqrt and floor then
// round exactly as on the host, so integer probe terms are identical.
#pragma once

#include <cstdint>

#include "graspmap/abi/hd.h"

// GM_LAMBDA_INLINE goes between a lambda's parameters and its body: a
// lambda is a function of its own, and one in a hot path must be inlined
// into its caller (which may be a target clone with POPCNT, see probes.cpp)
// rather than compiled once for the baseline target.
#ifdef __CUDACC__
#define GM_HD_INLINE __host__ __device__ __forceinline__
#define GM_LAMBDA_INLINE
#else
#if defined(__GNUC__)
#define GM_HD_INLINE inline __attribute__((always_inline))
#define GM_LAMBDA_INLINE __attribute__((always_inline))
#else
#define GM_HD_INLINE inline
#define GM_LAMBDA_INLINE
#endif
#endif

namespace graspmap {

// Set bits of a word: the POPCNT instruction where the host clone has it,
// __popcll on the device.
GM_HD_INLINE int popcount64(uint64_t v) {
#ifdef __CUDA_ARCH__
  return __popcll(v);
#else
  return __builtin_popcountll(v);
#endif
}

// Lowest set bit of a non-zero word.
GM_HD_INLINE int lowest_bit(uint64_t v) {
#ifdef __CUDA_ARCH__
  return __ffsll(static_cast<long long>(v)) - 1;
#else
  return __builtin_ctzll(v);
#endif
}

// std::min / std::max are host functions (constexpr only from C++14 on, and
// callable on the device only with --expt-relaxed-constexpr): these are both.
template <class T>
GM_HD_INLINE T hd_min(T a, T b) {
  return b < a ? b : a;
}
template <class T>
GM_HD_INLINE T hd_max(T a, T b) {
  return a < b ? b : a;
}

}  // namespace graspmap
