#include "graspmap/grid_moments.hpp"

#include <omp.h>

#include <vector>

#include "graspmap/sparse_grid.hpp"
#include "prepare_passes.hpp"

namespace graspmap {

namespace grid_moments_internal {

using Wide = VoxelMoments::Wide;

// Bit a of a bit's position within its word, as a mask over the word.
constexpr uint64_t kPositionBit[6] = {0xAAAAAAAAAAAAAAAAull, 0xCCCCCCCCCCCCCCCCull, 0xF0F0F0F0F0F0F0F0ull,
                                      0xFF00FF00FF00FF00ull, 0xFFFF0000FFFF0000ull, 0xFFFFFFFF00000000ull};

// Sum of the set bits' positions p and of p^2: p = sum_a 2^a [bit a of p],
// so p^2 = sum_a sum_b 2^(a+b) [bits a and b of p].
void position_sums(uint64_t word, int64_t& sp, int64_t& spp) {
  if (word == ~uint64_t(0)) {
    sp = 63 * 64 / 2;
    spp = 63 * 64 * 127 / 6;
    return;
  }
  sp = spp = 0;
  for (int a = 0; a < 6; ++a) {
    const uint64_t wa = word & kPositionBit[a];
    const int64_t na = popcount64(wa);
    sp += na << a;
    spp += na << (2 * a);
    for (int b = a + 1; b < 6; ++b) spp += int64_t(popcount64(wa & kPositionBit[b])) << (a + b + 1);
  }
}

// One occupied word: voxels 64 w + p of row (j, k), relative to the corner.
void add_word(VoxelMoments& m, uint64_t word, Wide first_x, int64_t j, int64_t k) {
  const int64_t n = popcount64(word);
  int64_t sp, spp;
  position_sums(word, sp, spp);
  m.add_row(n, n * first_x + sp, n * first_x * first_x + 2 * first_x * sp + spp, j, k);
}

// Each thread sums its share of `parts` with part(m, index); the sums are
// exact, so the order they are added in does not matter. A small grid is
// summed on the calling thread.
template <class Part>
VoxelMoments summed(int64_t parts, int threads, uint64_t grid_bytes, Part&& part) {
  VoxelMoments total;
  const bool many = prepare_passes::on_threads(grid_bytes);
#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_num_procs()) if (many)
  {
    VoxelMoments mine;
#pragma omp for schedule(static) nowait
    for (int64_t p = 0; p < parts; ++p) part(mine, p);
#pragma omp critical(grid_moments_sum)
    total += mine;
  }
  return total;
}

// Dense: by layers, the rows' words in storage order.
VoxelMoments occupied_moments(const OccupancyGrid& g, Index3 c, int threads) {
  const GridShape& s = g.shape();
  const int64_t wpr = s.words_per_row();
  return summed(s.nz, threads, g.bytes(), [&](VoxelMoments& m, int64_t dk) {
    for (int64_t dj = 0; dj < s.ny; ++dj) {
      const uint64_t* row = g.row_local(dj, dk);
      for (int64_t w = 0; w < wpr; ++w)
        if (row[w]) add_word(m, row[w], Wide(s.min.i) + 64 * w - c.i, s.min.j + dj - c.j, s.min.k + dk - c.k);
    }
  });
}

// Sparse: by entries of the top table, the stored bricks only (brick (bw,
// bj, bk) at (bk * by + bj) * bx + bw, its row (dj % 8, dk % 8) at word
// (dk % 8) * 8 + dj % 8).
VoxelMoments occupied_moments(const SparseGrid& g, Index3 c, int threads) {
  const GridShape& s = g.shape();
  const int64_t bx = s.words_per_row(), by = SparseGrid::bricks_y(s);
  const std::vector<uint32_t>& top = g.top();
  const uint64_t* words = g.words().data();
  return summed(int64_t(top.size()), threads, g.bytes(), [&](VoxelMoments& m, int64_t t) {
    if (top[size_t(t)] == 0) return;
    const int64_t bw = t % bx, bj = t / bx % by, bk = t / bx / by;
    const uint64_t* brick = words + uint64_t(top[size_t(t)]) * SparseGrid::kBrickWords;
    for (int64_t r = 0; r < int64_t(SparseGrid::kBrickWords); ++r) {
      const int64_t dj = bj * 8 + (r & 7), dk = bk * 8 + (r >> 3);
      if (brick[r] && dj < s.ny && dk < s.nz)
        add_word(m, brick[r], Wide(s.min.i) + 64 * bw - c.i, s.min.j + dj - c.j, s.min.k + dk - c.k);
    }
  });
}

}  // namespace grid_moments_internal

VoxelMoments occupied_moments(const Grid& grid, Index3 corner, int threads) {
  return grid.visit([&](const auto& g) { return grid_moments_internal::occupied_moments(g, corner, threads); });
}

}  // namespace graspmap
