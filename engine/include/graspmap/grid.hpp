// The dense bit-packed occupancy grid.
//
// Layout (documented in docs/architecture.md): the grid covers voxel indices
// [min.i, min.i+nx) x [min.j, min.j+ny) x [min.k, min.k+nz). Each row (j, k)
// is `words_per_row = ceil(nx/64)` 64-bit words; voxel i of the row is bit
// (i - min.i) % 64 (least significant first) of word (i - min.i) / 64. Rows are
// stored k-major: row r = (k - min.k) * ny + (j - min.j). The linear bit order
// is therefore the spec's voxel order, ascending (k, j, i) with x fastest.
// Bits past nx in a row's last word are always zero. Everything outside the
// grid reads as not occupied (the lattice is infinite, spec section 1).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/memory_budget.hpp"

namespace graspmap {

// The word sources of a row, for code written once for both layouts
// (grid.hpp: dense, sparse_grid.hpp: sparse). A dense row is a plain word
// pointer (nullptr: a row outside the grid); a sparse row is a SparseRow
// (sparse_grid.hpp) with its own row_word. Code templated on the row type
// compiles, for a dense row, to exactly the raw-pointer loads it had before.
#define GM_ROW_INLINE GM_HD_INLINE
GM_ROW_INLINE uint64_t row_word(const uint64_t* r, int64_t w) { return r[w]; }

// Bits a..b (local, 0 <= a <= b < the row's length) of row r: the masked
// popcount. Always inlined, so that the probes' hot loops compile it for
// their own target clones.
template <class Row>
GM_ROW_INLINE uint64_t count_row_bits(const Row& r, int64_t a, int64_t b) {
  int64_t wa = a >> 6, wb = b >> 6;
  uint64_t ma = ~uint64_t(0) << (a & 63);
  uint64_t mb = ~uint64_t(0) >> (63 - (b & 63));
  if (wa == wb) return uint64_t(popcount64(row_word(r, wa) & ma & mb));
  uint64_t n = uint64_t(popcount64(row_word(r, wa) & ma));
  for (int64_t w = wa + 1; w < wb; ++w) n += uint64_t(popcount64(row_word(r, w)));
  return n + uint64_t(popcount64(row_word(r, wb) & mb));
}

// Occupied voxels among i0..i1 (inclusive, world indices) of a bit row whose
// bit 0 is voxel `mini` and which is `nx` voxels long (a null row: outside
// the grid): count_row_bits on the part inside, for either layout.
template <class Row>
GM_ROW_INLINE uint64_t count_row_span(const Row& r, int64_t mini, int64_t nx, int64_t i0, int64_t i1) {
  if (!r) return 0;
  int64_t a = i0 - mini > 0 ? i0 - mini : 0;
  int64_t b = i1 - mini < nx - 1 ? i1 - mini : nx - 1;
  if (a > b) return 0;
  return count_row_bits(r, a, b);
}

// The words and masks of the span i0..i1 (world) of a row, clamped to the
// row as count_row_span clamps it: computed once for a test repeated on many
// rows over the same x range (a posed box's bounding range). Empty: w0 > w1.
// No default member initialisers: the probes keep one per posed box.
struct RowSpanMask {
  int64_t w0, w1;
  uint64_t m0, m1;  // the first word's mask and the last's (0 when w0 == w1: m0 holds both ends)
};
GM_ROW_INLINE RowSpanMask row_span_mask(int64_t mini, int64_t nx, int64_t i0, int64_t i1) {
  const int64_t a = i0 - mini > 0 ? i0 - mini : 0;
  const int64_t b = i1 - mini < nx - 1 ? i1 - mini : nx - 1;
  if (a > b) return {0, -1, 0, 0};
  const uint64_t ma = ~uint64_t(0) << (a & 63), mb = ~uint64_t(0) >> (63 - (b & 63));
  const int64_t wa = a >> 6, wb = b >> 6;
  return wa == wb ? RowSpanMask{wa, wb, ma & mb, 0} : RowSpanMask{wa, wb, ma, mb};
}

// Whether row r (of either layout; null: outside the grid) holds an
// occupied voxel under m: count_row_span(...) != 0 without the popcounts.
template <class Row>
GM_ROW_INLINE bool row_any(const Row& r, const RowSpanMask& m) {
  if (!r || m.w0 > m.w1) return false;
  uint64_t v = (row_word(r, m.w0) & m.m0) | (row_word(r, m.w1) & m.m1);
  for (int64_t w = m.w0 + 1; w < m.w1; ++w) v |= row_word(r, w);
  return v != 0;
}

// Voxel i (world) of a row of either layout: false outside the row.
template <class Row>
GM_ROW_INLINE bool row_has(const Row& r, int64_t mini, int64_t nx, int32_t i) {
  if (!r) return false;
  const int64_t di = int64_t(i) - mini;
  if (di < 0 || di >= nx) return false;
  return (row_word(r, di >> 6) >> (di & 63)) & 1u;
}

// Sets bits a..b (local, inclusive, a <= b) of a row given as a word writer
// `word(w)` returning uint64_t&: shared by both layouts' set_span.
template <class Word>
inline void set_row_bits(Word&& word, int64_t a, int64_t b) {
  int64_t wa = a >> 6, wb = b >> 6;
  uint64_t ma = ~uint64_t(0) << (a & 63);
  uint64_t mb = ~uint64_t(0) >> (63 - (b & 63));
  if (wa == wb) {
    word(wa) |= ma & mb;
    return;
  }
  word(wa) |= ma;
  for (int64_t w = wa + 1; w < wb; ++w) word(w) = ~uint64_t(0);
  word(wb) |= mb;
}

struct GridShape {
  Index3 min;                 // lowest voxel index covered
  int64_t nx = 0, ny = 0, nz = 0;
  GM_HD int64_t words_per_row() const { return (nx + 63) / 64; }
  GM_HD int64_t rows() const { return ny * nz; }
  // Bytes of the dense occupancy words, stated before anything is allocated.
  uint64_t bytes() const { return uint64_t(words_per_row()) * uint64_t(rows()) * 8u; }
  GM_HD bool in_bounds(int32_t i, int32_t j, int32_t k) const {
    return int64_t(i) - min.i >= 0 && int64_t(i) - min.i < nx && int64_t(j) - min.j >= 0 &&
           int64_t(j) - min.j < ny && int64_t(k) - min.k >= 0 && int64_t(k) - min.k < nz;
  }
  // Linear position of a voxel in the spec's voxel order (inside the grid).
  GM_HD uint64_t linear(int32_t i, int32_t j, int32_t k) const {
    return (uint64_t(int64_t(k) - min.k) * uint64_t(ny) + uint64_t(int64_t(j) - min.j)) * uint64_t(nx) +
           uint64_t(int64_t(i) - min.i);
  }
  // Clips voxels i0..i1 (world) of row (j, k) to local bits [a, b]; false
  // when nothing of it lies inside the grid.
  bool clip_span(int32_t i0, int32_t i1, int32_t j, int32_t k, int64_t& a, int64_t& b) const {
    int64_t dj = int64_t(j) - min.j, dk = int64_t(k) - min.k;
    if (dj < 0 || dj >= ny || dk < 0 || dk >= nz) return false;
    a = int64_t(i0) - min.i > 0 ? int64_t(i0) - min.i : 0;
    b = int64_t(i1) - min.i < nx - 1 ? int64_t(i1) - min.i : nx - 1;
    return a <= b;
  }
};

// A plain, copyable view of a dense grid's words (no ownership): what the
// probes run on, on the host and, with the words in device memory, in the
// CUDA kernels. Its row interface is OccupancyGrid's.
struct DenseGridView {
  using Row = const uint64_t*;
  using Layer = const uint64_t*;
  GridShape shape_;
  int64_t wpr = 0;
  const uint64_t* words = nullptr;
  GM_HD const GridShape& shape() const { return shape_; }
  GM_HD Row row(int32_t j, int32_t k) const {
    int64_t dj = int64_t(j) - shape_.min.j, dk = int64_t(k) - shape_.min.k;
    if (dj < 0 || dj >= shape_.ny || dk < 0 || dk >= shape_.nz) return nullptr;
    return words + (dk * shape_.ny + dj) * wpr;
  }
  GM_HD Layer layer_local(int64_t dk) const { return words + dk * shape_.ny * wpr; }
  GM_HD Row row_in_layer(Layer l, int64_t dj) const { return l + dj * wpr; }
};

// What both layouts derive from their row interface (row(j, k), shape(),
// set_span): lookups, span counts and voxel order, written once.
template <class Derived>
class RowGrid {
 public:
  bool in_bounds(int32_t i, int32_t j, int32_t k) const { return self().shape().in_bounds(i, j, k); }
  bool occupied(int32_t i, int32_t j, int32_t k) const {
    return row_has(self().row(j, k), self().shape().min.i, self().shape().nx, i);
  }
  void set(int32_t i, int32_t j, int32_t k) { static_cast<Derived&>(*this).set_span(i, i, j, k); }
  // Occupied voxels among i0..i1 (inclusive, world indices) of row (j, k):
  // a masked popcount over the row's words; parts outside the grid count 0.
  uint64_t count_span(int32_t i0, int32_t i1, int32_t j, int32_t k) const {
    return count_span_in_row(self().row(j, k), i0, i1);
  }
  template <class Row>
  uint64_t count_span_in_row(const Row& r, int64_t i0, int64_t i1) const {
    return count_row_span(r, self().shape().min.i, self().shape().nx, i0, i1);
  }
  // Linear position of a voxel in the spec's voxel order (inside the grid).
  uint64_t linear(int32_t i, int32_t j, int32_t k) const { return self().shape().linear(i, j, k); }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

// The dense layout. Its row interface (Row, row, row_local, layer_local,
// row_in_layer, for_each_word) is the one SparseGrid also has, so that the
// surface, normals, probes and sweep are written once, as templates over the
// grid type, and compile for this class to the plain pointer code.
class OccupancyGrid : public RowGrid<OccupancyGrid> {
 public:
  using Row = const uint64_t*;    // nullptr: a row outside the grid
  using Layer = const uint64_t*;  // the first row of a layer dk
  OccupancyGrid() = default;
  OccupancyGrid(double leaf, const GridShape& shape);  // allocates shape.bytes()
  // An all-empty grid of the same shape and leaf (the surface mask).
  static OccupancyGrid blank_like(const OccupancyGrid& g) { return OccupancyGrid(g.leaf_, g.shape_); }

  double leaf() const { return leaf_; }
  const GridShape& shape() const { return shape_; }
  uint64_t bytes() const { return words_.size() * 8u; }

  // Sets voxels i0..i1 (inclusive) of row (j, k); parts outside are ignored.
  void set_span(int32_t i0, int32_t i1, int32_t j, int32_t k);

  // Row (j, k) as a word pointer, or nullptr when the row is outside the grid.
  // Addressing through the view: one rule for the grid, its views and the
  // CUDA kernels.
  Row row(int32_t j, int32_t k) const { return view().row(j, k); }
  uint64_t* row_mut(int64_t dj, int64_t dk) { return words_.data() + (dk * shape_.ny + dj) * wpr_; }
  Row row_local(int64_t dj, int64_t dk) const { return row_in_layer(layer_local(dk), dj); }
  // Layer dk (local, inside the grid), then its row dj: the probes' walk
  // over the rows of a layer.
  Layer layer_local(int64_t dk) const { return view().layer_local(dk); }
  Row row_in_layer(Layer l, int64_t dj) const { return view().row_in_layer(l, dj); }
  // Calls f(w, dj, dk, word) for every word that may be non-zero (here: all),
  // in storage order.
  template <class F>
  void for_each_word(F&& f) const {
    const uint64_t* p = words_.data();
    for (int64_t dk = 0; dk < shape_.nz; ++dk)
      for (int64_t dj = 0; dj < shape_.ny; ++dj)
        for (int64_t w = 0; w < wpr_; ++w) f(w, dj, dk, *p++);
  }

  uint64_t count_all() const;
  DenseGridView view() const { return {shape_, wpr_, words_.data()}; }
  const std::vector<uint64_t>& words() const { return words_; }

 private:
  double leaf_ = 0;
  GridShape shape_;
  int64_t wpr_ = 0;
  std::vector<uint64_t> words_;
};

// Random lookups with the last row cached (OpenVDB's accessor idea): the
// hot loops (ray walks, neighbourhoods) step along a row most of the time.
// For either layout and its view (G::Row and row_word), host or device.
template <class G>
class GridAccessor {
 public:
  GM_HD explicit GridAccessor(const G& g) : g_(&g) {}
  GM_HD bool occupied(int32_t i, int32_t j, int32_t k) {
    if (j != cj_ || k != ck_) {
      cj_ = j;
      ck_ = k;
      row_ = g_->row(j, k);
    }
    return row_has(row_, g_->shape().min.i, g_->shape().nx, i);
  }

 private:
  const G* g_;
  typename G::Row row_{};
  int32_t cj_ = INT32_MIN, ck_ = INT32_MIN;
};

}  // namespace graspmap
