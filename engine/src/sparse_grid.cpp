#include "graspmap/sparse_grid.hpp"

#include <stdexcept>

namespace graspmap {

namespace {
int64_t bricks_along(int64_t n, int shift) { return (n + (int64_t(1) << shift) - 1) >> shift; }

// Offsets are uint32 (0 = the empty brick): up to 2^32 - 1 bricks, 2 TiB.
void check_brick_limit(uint64_t bricks) {
  if (bricks >= UINT32_MAX)
    throw std::runtime_error("the sparse grid would hold more than 2^32 bricks; use a coarser leaf size");
}
}  // namespace

uint64_t SparseGrid::brick_count(const GridShape& s) {
  return uint64_t(s.words_per_row()) * uint64_t(bricks_y(s)) *
         uint64_t(bricks_along(s.nz, kBrickShiftZ));
}

uint64_t SparseGrid::bytes_for(const GridShape& s, uint64_t stored) {
  return brick_count(s) * 4u + (stored + 1) * kBrickWords * 8u;
}

SparseGrid::SparseGrid(double leaf, const GridShape& shape, const std::vector<bool>& bricks)
    : leaf_(leaf),
      shape_(shape),
      bx_(shape.words_per_row()),
      by_(bricks_y(shape)),
      bz_(bricks_along(shape.nz, kBrickShiftZ)) {
  if (bricks.size() != brick_count(shape)) throw std::logic_error("SparseGrid: one flag per brick expected");
  uint64_t n = 0;
  for (bool b : bricks) n += b;
  check_brick_limit(n);
  top_.assign(bricks.size(), 0u);
  words_.assign(size_t((n + 1) * kBrickWords), 0u);
  uint32_t next = 1;
  for (size_t b = 0; b < bricks.size(); ++b)
    if (bricks[b]) top_[b] = next++;
}

SparseGrid SparseGrid::blank_like(const SparseGrid& g) {
  SparseGrid s;
  s.leaf_ = g.leaf_;
  s.shape_ = g.shape_;
  s.bx_ = g.bx_;
  s.by_ = g.by_;
  s.bz_ = g.bz_;
  s.top_ = g.top_;
  s.words_.assign(g.words_.size(), 0u);
  return s;
}

void SparseGrid::set_span(int32_t i0, int32_t i1, int32_t j, int32_t k) {
  int64_t a = 0, b = 0;
  if (!shape_.clip_span(i0, i1, j, k, a, b)) return;
  const int64_t dj = int64_t(j) - shape_.min.j, dk = int64_t(k) - shape_.min.k;
  const int64_t in_brick = (dk & 7) * 8 + (dj & 7);
  set_row_bits(
      [&](int64_t w) -> uint64_t& {
        uint32_t& off = top_[size_t(brick_of(w, dj, dk))];
        if (off == 0) {  // not stored yet: append an empty brick
          check_brick_limit(words_.size() / kBrickWords);
          off = uint32_t(words_.size() / kBrickWords);
          words_.resize(words_.size() + kBrickWords, 0u);
        }
        return words_[size_t(uint64_t(off) * kBrickWords + uint64_t(in_brick))];
      },
      a, b);
}

uint64_t SparseGrid::count_all() const {
  uint64_t n = 0;
  for (uint64_t w : words_) n += uint64_t(__builtin_popcountll(w));
  return n;
}

}  // namespace graspmap
