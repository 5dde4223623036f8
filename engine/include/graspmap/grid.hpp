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
#include <string>
#include <vector>

#include "graspmap/geometry.hpp"

namespace graspmap {

// Occupied voxels among i0..i1 (inclusive, world indices) of a bit row whose
// bit 0 is voxel `mini` and which is `nx` voxels long (NULL: a row outside
// the grid): the masked popcount behind OccupancyGrid::count_span. Always
// inlined, so that the probes' hot loop compiles it for its own target clones.
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline uint64_t count_row_span(const uint64_t* r, int64_t mini, int64_t nx, int64_t i0, int64_t i1) {
  if (!r) return 0;
  int64_t a = i0 - mini > 0 ? i0 - mini : 0;
  int64_t b = i1 - mini < nx - 1 ? i1 - mini : nx - 1;
  if (a > b) return 0;
  int64_t wa = a >> 6, wb = b >> 6;
  uint64_t ma = ~uint64_t(0) << (a & 63);
  uint64_t mb = ~uint64_t(0) >> (63 - (b & 63));
  if (wa == wb) return uint64_t(__builtin_popcountll(r[wa] & ma & mb));
  uint64_t n = uint64_t(__builtin_popcountll(r[wa] & ma));
  for (int64_t w = wa + 1; w < wb; ++w) n += uint64_t(__builtin_popcountll(r[w]));
  return n + uint64_t(__builtin_popcountll(r[wb] & mb));
}

struct GridShape {
  Index3 min;                 // lowest voxel index covered
  int64_t nx = 0, ny = 0, nz = 0;
  int64_t words_per_row() const { return (nx + 63) / 64; }
  int64_t rows() const { return ny * nz; }
  // Bytes of the occupancy words, stated before anything is allocated.
  uint64_t bytes() const { return uint64_t(words_per_row()) * uint64_t(rows()) * 8u; }
};

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  OccupancyGrid(double leaf, const GridShape& shape);  // allocates shape.bytes()

  double leaf() const { return leaf_; }
  const GridShape& shape() const { return shape_; }
  uint64_t bytes() const { return words_.size() * 8u; }

  bool in_bounds(int32_t i, int32_t j, int32_t k) const {
    return int64_t(i) - shape_.min.i >= 0 && int64_t(i) - shape_.min.i < shape_.nx &&
           int64_t(j) - shape_.min.j >= 0 && int64_t(j) - shape_.min.j < shape_.ny &&
           int64_t(k) - shape_.min.k >= 0 && int64_t(k) - shape_.min.k < shape_.nz;
  }
  bool occupied(int32_t i, int32_t j, int32_t k) const;
  void set(int32_t i, int32_t j, int32_t k);
  // Sets voxels i0..i1 (inclusive) of row (j, k); parts outside are ignored.
  void set_span(int32_t i0, int32_t i1, int32_t j, int32_t k);

  // Row (j, k) as a word pointer, or nullptr when the row is outside the grid.
  const uint64_t* row(int32_t j, int32_t k) const {
    int64_t dj = int64_t(j) - shape_.min.j, dk = int64_t(k) - shape_.min.k;
    if (dj < 0 || dj >= shape_.ny || dk < 0 || dk >= shape_.nz) return nullptr;
    return words_.data() + (dk * shape_.ny + dj) * wpr_;
  }
  uint64_t* row_mut(int64_t dj, int64_t dk) { return words_.data() + (dk * shape_.ny + dj) * wpr_; }
  const uint64_t* row_local(int64_t dj, int64_t dk) const {
    return words_.data() + (dk * shape_.ny + dj) * wpr_;
  }

  // Occupied voxels among i0..i1 (inclusive, world indices) of row (j, k):
  // a masked popcount over the row's words; parts outside the grid count 0.
  uint64_t count_span(int32_t i0, int32_t i1, int32_t j, int32_t k) const {
    return count_span_in_row(row(j, k), i0, i1);
  }
  uint64_t count_span_in_row(const uint64_t* r, int64_t i0, int64_t i1) const {
    return count_row_span(r, shape_.min.i, shape_.nx, i0, i1);
  }

  uint64_t count_all() const;
  // Linear position of a voxel in the spec's voxel order (inside the grid).
  uint64_t linear(int32_t i, int32_t j, int32_t k) const {
    return (uint64_t(int64_t(k) - shape_.min.k) * uint64_t(shape_.ny) +
            uint64_t(int64_t(j) - shape_.min.j)) * uint64_t(shape_.nx) +
           uint64_t(int64_t(i) - shape_.min.i);
  }

 private:
  double leaf_ = 0;
  GridShape shape_;
  int64_t wpr_ = 0;
  std::vector<uint64_t> words_;
};

// Random lookups with the last row cached (OpenVDB's accessor idea): the
// hot loops (ray walks, neighbourhoods) step along a row most of the time.
class GridAccessor {
 public:
  explicit GridAccessor(const OccupancyGrid& g) : g_(&g) {}
  bool occupied(int32_t i, int32_t j, int32_t k) {
    if (j != cj_ || k != ck_) {
      cj_ = j;
      ck_ = k;
      row_ = g_->row(j, k);
    }
    if (!row_) return false;
    int64_t di = int64_t(i) - g_->shape().min.i;
    if (di < 0 || di >= g_->shape().nx) return false;
    return (row_[di >> 6] >> (di & 63)) & 1u;
  }

 private:
  const OccupancyGrid* g_;
  const uint64_t* row_ = nullptr;
  int32_t cj_ = INT32_MIN, ck_ = INT32_MIN;
};

// Memory the machine can give this process now: MemAvailable, or the cgroup
// limit minus current usage where that is lower. 0 when unknown.
uint64_t available_memory_bytes();

// Throws std::runtime_error naming the estimate when `bytes` would not fit.
void require_memory(uint64_t bytes, const std::string& what);

std::string format_bytes(uint64_t bytes);

}  // namespace graspmap
