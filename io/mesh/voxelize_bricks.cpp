// Bit operations on one brick's 64-word masks: 6-connected components,
// popcounts, the samples the classification takes.
#include <cstdint>
#include <cstring>
#include <vector>

#include "voxelize_internal.hpp"

namespace graspmap::io::voxelize_internal {

namespace {

uint64_t rev64(uint64_t x) {
  x = __builtin_bswap64(x);
  x = ((x >> 4) & 0x0F0F0F0F0F0F0F0FULL) | ((x & 0x0F0F0F0F0F0F0F0FULL) << 4);
  x = ((x >> 2) & 0x3333333333333333ULL) | ((x & 0x3333333333333333ULL) << 2);
  return ((x >> 1) & 0x5555555555555555ULL) | ((x & 0x5555555555555555ULL) << 1);
}

// The runs of set bits of m that hold a bit of s (s a subset of m): adding s
// to m carries through each run from its seed upwards; the same on the
// reversed word goes downwards.
uint64_t runs_hit(uint64_t m, uint64_t s) {
  if (!s) return 0;
  const uint64_t up = (((m + s) ^ m) & m) | s;
  const uint64_t rm = rev64(m), rs = rev64(s);
  return up | rev64((((rm + rs) ^ rm) & rm) | rs);
}

}  // namespace

size_t components(const uint64_t* m, std::vector<uint64_t>& out) {
  uint64_t rest[kWords], cur[kWords];
  std::memcpy(rest, m, sizeof rest);
  size_t c = 0;
  for (int r0 = 0; r0 < kWords; ++r0)
    while (rest[r0]) {
      std::memset(cur, 0, sizeof cur);
      cur[r0] = runs_hit(rest[r0], rest[r0] & (~rest[r0] + 1));
      for (bool changed = true; changed;) {
        changed = false;
        for (int pass = 0; pass < 2; ++pass)
          for (int q = 0; q < kWords; ++q) {
            const int r = pass ? kWords - 1 - q : q;
            if (!rest[r]) continue;
            const int dj = r & 7, dk = r >> 3;
            uint64_t nb = cur[r];
            if (dj > 0) nb |= cur[r - 1];
            if (dj < 7) nb |= cur[r + 1];
            if (dk > 0) nb |= cur[r - 8];
            if (dk < 7) nb |= cur[r + 8];
            const uint64_t g = runs_hit(rest[r], nb & rest[r]);
            if (g != cur[r]) cur[r] = g, changed = true;
          }
      }
      for (int r = 0; r < kWords; ++r) rest[r] &= ~cur[r];
      out.insert(out.end(), cur, cur + kWords);
      ++c;
    }
  return c;
}

void brick_components(const Bricks& g, uint64_t b, int kind, uint64_t* m, std::vector<uint64_t>& out) {
  out.clear();
  if (kind == 1) {
    g.valid(b, m);
    out.insert(out.end(), m, m + kWords);
  } else {
    components(m, out);
  }
}

uint64_t popcount(const uint64_t* m) {
  uint64_t c = 0;
  for (int r = 0; r < kWords; ++r) c += uint64_t(__builtin_popcountll(m[r]));
  return c;
}

void central_voxel(const uint64_t* m, int& r_out, int& bit_out) {
  int64_t sx = 0, sy = 0, sz = 0, n = 0;
  for (int r = 0; r < kWords; ++r)
    for (uint64_t x = m[r]; x; x &= x - 1) sx += __builtin_ctzll(x), sy += r & 7, sz += r >> 3, ++n;
  int64_t best = INT64_MAX;
  r_out = 0, bit_out = 0;
  for (int r = 0; r < kWords; ++r)
    for (uint64_t x = m[r]; x; x &= x - 1) {
      const int64_t bit = __builtin_ctzll(x);
      const int64_t dx = bit * n - sx, dy = (r & 7) * n - sy, dz = (r >> 3) * n - sz;
      const int64_t d = dx * dx + dy * dy + dz * dz;
      if (d < best) best = d, r_out = r, bit_out = int(bit);
    }
}

void end_voxels(const uint64_t* m, int& r0, int& b0, int& r1, int& b1) {
  r0 = 0;
  while (!m[r0]) ++r0;
  b0 = __builtin_ctzll(m[r0]);
  r1 = kWords - 1;
  while (!m[r1]) --r1;
  b1 = 63 - __builtin_clzll(m[r1]);
}
}  // namespace graspmap::io::voxelize_internal
