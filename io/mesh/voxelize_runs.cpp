// The output: the occupied voxels (shell or inside) as maximal runs along x
// in spec order (k, j ascending), and the shell voxels' labels.
#include <algorithm>
#include <utility>
#include <vector>

#include "voxelize_internal.hpp"

namespace graspmap::io::voxelize_internal {

namespace {

// Word r (a row) of a brick of state s: its shell and inside bits.
uint64_t occupied_word(const Bricks& g, uint32_t s, int r) {
  if (s == kOutside) return 0;
  if (s == kInside) return ~uint64_t(0);
  return g.shell[size_t(s - kFirstSlot) * kWords + size_t(r)] |
         (g.inside.empty() ? 0 : g.inside[size_t(s - kFirstSlot) * kWords + size_t(r)]);
}

// The runs of row (j, k).
void emit_row(const Bricks& g, const int64_t L[3], int64_t j, int64_t k, const RunSink& run) {
  const uint64_t tail = (g.n[0] & 63) ? (uint64_t(1) << (g.n[0] & 63)) - 1 : ~uint64_t(0);
  const int r = int((k & 7) * 8 + (j & 7));
  const uint32_t* tops = &g.top[size_t(g.id(0, j >> 3, k >> 3))];
  int64_t start = -1;
  for (int64_t w = 0; w < g.bx; ++w) {
    uint64_t word = occupied_word(g, tops[w], r);
    if (w == g.bx - 1) word &= tail;
    // Runs across word boundaries: `start` carries an open run.
    int64_t i = 0;
    while (i < 64) {
      if (start < 0) {
        const uint64_t rest = word & (i ? ~uint64_t(0) << i : ~uint64_t(0));
        if (!rest) break;
        i = __builtin_ctzll(rest);
        start = w * 64 + i;
      }
      const uint64_t gap = ~word & (i ? ~uint64_t(0) << i : ~uint64_t(0));
      if (!gap) break;  // the run goes on into the next word
      i = __builtin_ctzll(gap);
      run(Index3{int32_t(start + L[0]), int32_t(j + L[1]), int32_t(k + L[2])}, uint32_t(w * 64 + i - start));
      start = -1;
    }
  }
  if (start >= 0)
    run(Index3{int32_t(start + L[0]), int32_t(j + L[1]), int32_t(k + L[2])}, uint32_t(g.n[0] - start));
}

}  // namespace

uint64_t count_inside(const Bricks& g) {
  uint64_t inside = 0;
  uint64_t m[kWords];
  for (uint64_t b = 0; b < g.count; ++b) {
    const uint32_t s = g.top[size_t(b)];
    if (s == kInside) {
      g.valid(b, m);
      inside += popcount(m);
    } else if (s >= kFirstSlot && !g.inside.empty()) {
      inside += popcount(&g.inside[size_t(s - kFirstSlot) * kWords]);
    }
  }
  return inside;
}

void emit_runs(const Bricks& g, const int64_t L[3], const RunSink& run) {
  for (int64_t k = 0; k < g.n[2]; ++k)
    for (int64_t j = 0; j < g.n[1]; ++j) emit_row(g, L, j, k, run);
}

void collect_labels(ShellLabels& lab, const Bricks& g, const int64_t L[3], std::vector<VoxelLabel>& out) {
  std::vector<std::pair<uint64_t, uint32_t>> all;
  for (auto& p : lab) all.insert(all.end(), p.begin(), p.end()), std::vector<std::pair<uint64_t, uint32_t>>().swap(p);
  std::sort(all.begin(), all.end());
  out.clear();
  for (size_t q = 0; q < all.size(); ++q) {
    if (q > 0 && all[q].first == all[q - 1].first) continue;
    uint64_t li = all[q].first;
    int64_t i = int64_t(li % uint64_t(g.n[0]));
    int64_t j = int64_t((li / uint64_t(g.n[0])) % uint64_t(g.n[1]));
    int64_t k = int64_t(li / (uint64_t(g.n[0]) * uint64_t(g.n[1])));
    out.push_back({Index3{int32_t(i + L[0]), int32_t(j + L[1]), int32_t(k + L[2])}, all[q].second});
  }
}

}  // namespace graspmap::io::voxelize_internal
