// The sparse layout (OpenVDB's idea): the grid's voxel box cut into bricks of
// 64 (x) x 8 (y) x 8 (z) voxels, and only the bricks holding an occupied voxel
// stored. One brick row is exactly one 64-bit word of the dense layout (same
// bit order: voxel i is bit (i - min.i) % 64), so every row operation of the
// dense grid (masked popcounts of a word range, shifted ANDs, bit lookups)
// applies word by word; only the address of word w of row (j, k) differs.
//
// Top level: a dense table of one uint32 brick offset per brick of the box,
// brick (bw, bj, bk) at (bk * by + bj) * bx + bw with bx = words_per_row,
// by = ceil(ny / 8), bz = ceil(nz / 8); offset 0 is a shared all-zero brick,
// so an empty brick reads as zero words without a branch. A table, not a
// hash: a word lookup is two dependent loads and no probe sequence, the
// order is fixed (deterministic), and its size, 4 bytes per 4096 voxels of
// the box (1/128 of the dense grid's bytes), is known before anything is
// allocated and counted in the budget. A hash would pay off only where even
// 1/128 of the dense bytes does not fit (docs/architecture.md).
//
// Bricks are stored in top-table order, 64 words each, word (dk % 8) * 8 +
// (dj % 8) of a brick being its row (dj, dk). Memory:
//   4 * bx * by * bz + 512 * (occupied bricks + 1) bytes.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/grid.hpp"

namespace graspmap {

// A row of the sparse layout: the brick offsets of its brick row (one per
// word) and the row's first word inside brick 0. Null: outside the grid.
struct SparseRow {
  const uint32_t* top = nullptr;
  const uint64_t* base = nullptr;
  GM_HD explicit operator bool() const { return top != nullptr; }
};

// Word w of a sparse row: the brick is looked up per word (one load); a span
// within one word (most of them) is one brick.
GM_ROW_INLINE uint64_t row_word(const SparseRow& r, int64_t w) { return r.base[uint64_t(r.top[w]) << 6]; }

// A plain, copyable view of a sparse grid (no ownership), with its row
// interface: what the probes run on, host or device (DenseGridView's twin).
struct SparseGridView {
  using Row = SparseRow;
  using Layer = SparseRow;
  GridShape shape_;
  int64_t bx = 0, by = 0;
  const uint32_t* top = nullptr;
  const uint64_t* words = nullptr;
  GM_HD const GridShape& shape() const { return shape_; }
  GM_HD Layer layer_local(int64_t dk) const { return {top + (dk >> 3) * by * bx, words + (dk & 7) * 8}; }
  GM_HD Row row_in_layer(const Layer& l, int64_t dj) const { return {l.top + (dj >> 3) * bx, l.base + (dj & 7)}; }
  GM_HD Row row(int32_t j, int32_t k) const {
    int64_t dj = int64_t(j) - shape_.min.j, dk = int64_t(k) - shape_.min.k;
    if (dj < 0 || dj >= shape_.ny || dk < 0 || dk >= shape_.nz) return Row{};
    return row_in_layer(layer_local(dk), dj);
  }
};

class SparseGrid : public RowGrid<SparseGrid> {
 public:
  using Row = SparseRow;
  using Layer = SparseRow;  // the layer's first brick row, word offset of dk % 8
  static constexpr int kBrickShiftY = 3, kBrickShiftZ = 3;  // 8 x 8 rows of one word
  static constexpr uint64_t kBrickWords = 64;

  SparseGrid() = default;
  // The grid of `shape` holding the bricks flagged in `bricks` (one flag per
  // brick, top-table order; bricks.size() == brick_count(shape)), all empty.
  SparseGrid(double leaf, const GridShape& shape, const std::vector<bool>& bricks);
  // The same bricks, all empty (the surface mask: a subset of the occupied voxels).
  static SparseGrid blank_like(const SparseGrid& g);

  // Bricks of the top table of `shape`, and the bytes of a grid holding
  // `stored` of them: stated before anything is allocated.
  static uint64_t brick_count(const GridShape& shape);
  static uint64_t bytes_for(const GridShape& shape, uint64_t stored);

  double leaf() const { return leaf_; }
  const GridShape& shape() const { return shape_; }
  uint64_t bytes() const { return top_.size() * 4u + words_.size() * 8u; }
  uint64_t stored_bricks() const { return words_.size() / kBrickWords - 1; }
  // Brick rows along y of a grid of `shape`, and the top-table index of brick
  // (bw, bj, bk): the one addressing rule of the table, for the grid and for
  // callers that flag bricks before it exists.
  static int64_t bricks_y(const GridShape& shape) {
    return (shape.ny + (int64_t(1) << kBrickShiftY) - 1) >> kBrickShiftY;
  }
  static uint64_t top_index(int64_t bx, int64_t by, int64_t bw, int64_t bj, int64_t bk) {
    return uint64_t((bk * by + bj) * bx + bw);
  }
  // The brick holding word w of row (dj, dk).
  uint64_t brick_of(int64_t w, int64_t dj, int64_t dk) const {
    return top_index(bx_, by_, w, dj >> kBrickShiftY, dk >> kBrickShiftZ);
  }

  // Sets voxels i0..i1 of row (j, k), parts outside ignored; a brick not yet
  // stored is added (appended: the build allocates them all up front).
  void set_span(int32_t i0, int32_t i1, int32_t j, int32_t k);

  // Rows through the view: one addressing rule for the grid, its views
  // and the CUDA kernels.
  SparseGridView view() const { return {shape_, bx_, by_, top_.data(), words_.data()}; }
  Row row(int32_t j, int32_t k) const { return view().row(j, k); }
  Row row_local(int64_t dj, int64_t dk) const { return row_in_layer(layer_local(dk), dj); }
  Layer layer_local(int64_t dk) const { return view().layer_local(dk); }
  Row row_in_layer(const Layer& l, int64_t dj) const { return view().row_in_layer(l, dj); }
  const std::vector<uint32_t>& top() const { return top_; }
  const std::vector<uint64_t>& words() const { return words_; }
  // Calls f(w, dj, dk, word) for every word of every stored brick inside the
  // grid (the others are zero), in top-table order.
  template <class F>
  void for_each_word(F&& f) const {
    for (int64_t bk = 0; bk < bz_; ++bk)
      for (int64_t bj = 0; bj < by_; ++bj)
        for (int64_t bw = 0; bw < bx_; ++bw) {
          const uint32_t b = top_[size_t(top_index(bx_, by_, bw, bj, bk))];
          if (b == 0) continue;
          const uint64_t* words = words_.data() + uint64_t(b) * kBrickWords;
          for (int64_t r = 0; r < int64_t(kBrickWords); ++r) {
            const int64_t dj = bj * 8 + (r & 7), dk = bk * 8 + (r >> 3);
            if (dj < shape_.ny && dk < shape_.nz) f(bw, dj, dk, words[r]);
          }
        }
  }

  uint64_t count_all() const;

 private:
  double leaf_ = 0;
  GridShape shape_;
  int64_t bx_ = 0, by_ = 0, bz_ = 0;  // bricks per axis
  std::vector<uint32_t> top_;         // brick offsets, 0 = the empty brick
  std::vector<uint64_t> words_;       // brick b at b * 64; brick 0 stays zero
};

}  // namespace graspmap
