#include "graspmap/wide_span_counts.hpp"

#include <atomic>
#include <cstdlib>

#include "graspmap/span_template.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define GM_WIDE_X86 1
#include <immintrin.h>
#else
#define GM_WIDE_X86 0
#endif

namespace graspmap {

namespace wide_span_internal {

#if GM_WIDE_X86
#define GM_AVX512 __attribute__((target("avx512f,avx512dq,avx512vpopcntdq")))

// Every lane. The shifts are written in their zero-masked forms with it: the
// unmasked intrinsics start from _mm512_undefined_epi32, which GCC 12 warns
// about (-Wmaybe-uninitialized); the instructions are the same.
constexpr __mmask8 kAll = 0xFF;

// The sum of the eight lanes (_mm512_reduce_add_epi64, without its
// undefined start).
GM_AVX512 inline uint64_t lane_sum(__m512i v) {
  const __m256i q = _mm256_add_epi64(_mm512_maskz_extracti64x4_epi64(0xF, v, 0), _mm512_maskz_extracti64x4_epi64(0xF, v, 1));
  const __m128i d = _mm_add_epi64(_mm256_castsi256_si128(q), _mm256_extracti128_si256(q, 1));
  return uint64_t(_mm_cvtsi128_si64(_mm_add_epi64(d, _mm_unpackhi_epi64(d, d))));
}

// The middle words of the lanes of `longer` (spans over three words or
// more), added to their counts.
GM_AVX512 __m512i add_middle_words(__m512i cnt, __mmask8 longer, __m512i first, __m512i last, const uint64_t* at) {
  alignas(64) int64_t w0[8], w1[8];
  alignas(64) uint64_t n[8];
  _mm512_store_si512(w0, first);
  _mm512_store_si512(w1, last);
  _mm512_store_si512(n, cnt);
  for (unsigned m = longer; m; m &= m - 1) {
    const int l = __builtin_ctz(m);
    for (int64_t w = w0[l] + 1; w < w1[l]; ++w) n[l] += uint64_t(__builtin_popcountll(at[w]));
  }
  return _mm512_load_si512(n);
}

// The counts of rows rs[r, r + 8) (lanes of `live`), one per 64-bit lane.
GM_AVX512 inline __m512i count_eight(const SpanRow* rs, __mmask8 live, const long long* base, __m512i vsj,
                                     __m512i vsk, __m512i vx0, bool flip) {
  const __m512i zero = _mm512_setzero_si512(), ones = _mm512_set1_epi64(-1), k63 = _mm512_set1_epi64(63);
  // A lane is one SpanRow {dj, dk, a, c}: four int16, dj lowest.
  const __m512i s = _mm512_maskz_loadu_epi64(live, rs);
  const __m512i dj = _mm512_maskz_srai_epi64(kAll, _mm512_maskz_slli_epi64(kAll, s, 48), 48);
  const __m512i dk = _mm512_maskz_srai_epi64(kAll, _mm512_maskz_slli_epi64(kAll, s, 32), 48);
  const __m512i sa = _mm512_maskz_srai_epi64(kAll, _mm512_maskz_slli_epi64(kAll, s, 16), 48);
  const __m512i sc = _mm512_maskz_srai_epi64(kAll, s, 48);
  const __m512i a = flip ? _mm512_sub_epi64(vx0, sc) : _mm512_add_epi64(vx0, sa);
  const __m512i c = flip ? _mm512_sub_epi64(vx0, sa) : _mm512_add_epi64(vx0, sc);
  const __m512i off = _mm512_add_epi64(_mm512_mullo_epi64(dj, vsj), _mm512_mullo_epi64(dk, vsk));
  const __m512i wa = _mm512_maskz_srai_epi64(kAll, a, 6), wb = _mm512_maskz_srai_epi64(kAll, c, 6);
  const __mmask8 same = _mm512_mask_cmpeq_epi64_mask(live, wa, wb);
  const __mmask8 two = live & __mmask8(~same);
  const __m512i first = _mm512_add_epi64(off, wa), last = _mm512_add_epi64(off, wb);
  const __m512i lo = _mm512_mask_i64gather_epi64(zero, live, first, base, 8);
  // Most spans lie in one word: then no second gather.
  const __m512i hi = two ? _mm512_mask_i64gather_epi64(zero, two, last, base, 8) : zero;
  // count_row_bits' masks: bits from a in the first word, up to c in the last.
  const __m512i ma = _mm512_maskz_sllv_epi64(kAll, ones, _mm512_and_si512(a, k63));
  const __m512i mb = _mm512_maskz_srlv_epi64(kAll, ones, _mm512_sub_epi64(k63, _mm512_and_si512(c, k63)));
  const __m512i m1 = _mm512_mask_and_epi64(ma, same, ma, mb);
  __m512i cnt = _mm512_add_epi64(_mm512_popcnt_epi64(_mm512_and_si512(lo, m1)),
                                 _mm512_maskz_popcnt_epi64(two, _mm512_and_si512(hi, mb)));
  const __mmask8 longer = _mm512_mask_cmpgt_epi64_mask(two, _mm512_sub_epi64(wb, wa), _mm512_set1_epi64(1));
  if (longer) cnt = add_middle_words(cnt, longer, first, last, reinterpret_cast<const uint64_t*>(base));
  return cnt;
}

GM_AVX512 uint32_t count_avx512(const SpanRow* rs, uint32_t r0, uint32_t r1, const uint64_t* at_v, int64_t sj,
                                int64_t sk, int64_t x0, bool flip, uint32_t n, uint32_t cap) {
  static_assert(sizeof(SpanRow) == 8, "one SpanRow per 64-bit lane");
  const long long* base = reinterpret_cast<const long long*>(at_v);
  const __m512i vsj = _mm512_set1_epi64(sj), vsk = _mm512_set1_epi64(sk), vx0 = _mm512_set1_epi64(x0);
  if (cap == UINT32_MAX) {
    // No stop (the region's count): the sum of every row.
    __m512i acc = _mm512_setzero_si512();
    for (uint32_t r = r0; r < r1; r += 8) {
      const uint32_t left = r1 - r;
      const __mmask8 live = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1);
      acc = _mm512_add_epi64(acc, count_eight(rs + r, live, base, vsj, vsk, vx0, flip));
    }
    return n + uint32_t(lane_sum(acc));
  }
  for (uint32_t r = r0; r < r1; r += 8) {
    const uint32_t left = r1 - r;
    const __mmask8 live = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1);
    const __m512i cnt = count_eight(rs + r, live, base, vsj, vsk, vx0, flip);
    const uint64_t batch = lane_sum(cnt);
    if (uint64_t(n) + batch >= cap) {
      // The row that reaches the cap, as the row-by-row loop stops there.
      alignas(64) uint64_t v[8];
      _mm512_store_si512(v, cnt);
      for (uint32_t l = 0;; ++l) {
        n += uint32_t(v[l]);
        if (n >= cap) return n;
      }
    }
    n += uint32_t(batch);
  }
  return n;
}

WideSpanCount supported() {
  __builtin_cpu_init();
  const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                   __builtin_cpu_supports("avx512vpopcntdq");
  return has ? &count_avx512 : nullptr;
}
#else
WideSpanCount supported() { return nullptr; }
#endif

bool env_allows() {
  const char* v = std::getenv("GRASPMAP_NO_AVX512");
  return !(v && *v && *v != '0');
}

std::atomic<WideSpanCount>& active() {
  static std::atomic<WideSpanCount> a{env_allows() ? supported() : nullptr};
  return a;
}

}  // namespace wide_span_internal

WideSpanCount wide_span_count() { return wide_span_internal::active().load(std::memory_order_relaxed); }

bool set_wide_span_count(bool on) {
  static const WideSpanCount available = wide_span_internal::supported();
  const WideSpanCount f = on ? available : nullptr;
  wide_span_internal::active().store(f, std::memory_order_relaxed);
  return f != nullptr;
}

}  // namespace graspmap
