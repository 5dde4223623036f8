// The occupied centres of a span template's rows over a dense grid, eight
// rows at a time with AVX-512 (VPOPCNTQ on the gathered words of the rows'
// spans), where the processor has it. The counts are integers, so the
// result is the row-by-row loop's (probe_boxes_template), stop included.
// Host only: the CUDA build never includes this header in device code.
#pragma once

#include <cstdint>

namespace graspmap {

struct SpanRow;

// The rows rs[r0, r1) of a template at the voxel whose row starts at `at_v`
// (word 0 of row (v.j, v.k)): row (dj, dk) is the word offset dj sj + dk sk,
// its span [x0 + a, x0 + c], or [x0 - c, x0 - a] when `flip`. Every row lies
// in the grid and every span is non-empty. Adds their counts to `n` one row
// at a time and stops after the first row that brings it to `cap`; returns n.
using WideSpanCount = uint32_t (*)(const SpanRow* rs, uint32_t r0, uint32_t r1, const uint64_t* at_v, int64_t sj,
                                   int64_t sk, int64_t x0, bool flip, uint32_t n, uint32_t cap);

// The AVX-512 count when this processor has it and it is enabled, else null
// (the caller's row-by-row loop). Read per call: one relaxed load.
WideSpanCount wide_span_count();

// Turns the AVX-512 count on or off (tests compare both paths on one
// processor; GRASPMAP_NO_AVX512=1 in the environment turns it off at start).
// Returns whether it is on afterwards: never where the processor lacks it.
bool set_wide_span_count(bool on);

}  // namespace graspmap
