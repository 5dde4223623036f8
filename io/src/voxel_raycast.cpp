#include "graspmap/io/voxel_raycast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace graspmap::io {

VoxelScene::VoxelScene(const std::vector<Index3>& voxels, double leaf, uint64_t max_bytes) : h_(leaf) {
  if (!(leaf > 0) || !std::isfinite(leaf)) throw std::runtime_error("ray casting: the leaf size must be > 0");
  n_ = voxels.size();
  if (!n_) return;
  int64_t lo[3] = {voxels[0].i, voxels[0].j, voxels[0].k}, hi[3] = {lo[0], lo[1], lo[2]};
  for (const Index3& v : voxels) {
    const int64_t c[3] = {v.i, v.j, v.k};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  }
  for (int a = 0; a < 3; ++a) lo_[a] = lo[a], dim_[a] = hi[a] - lo[a] + 1;
  for (int a = 0; a < 3; ++a)
    bdim_[a] = floor_div(lo_[a] + dim_[a] - 1, kBlock) - floor_div(lo_[a], kBlock) + 1, blo_[a] = floor_div(lo_[a], kBlock);
  const double block_cells = double(bdim_[0]) * double(bdim_[1]) * double(bdim_[2]);
  // The bitset of blocks and its ranks: 1.5 bits per block of the box.
  if (block_cells * 1.5 / 8 > double(max_bytes))
    throw std::runtime_error("ray casting: the voxels' bounding box of " + std::to_string(dim_[0]) + " x " +
                             std::to_string(dim_[1]) + " x " + std::to_string(dim_[2]) +
                             " cells is too large; use a coarser leaf");
  blocks_.assign(size_t((uint64_t(block_cells) + 63) / 64), 0);
  for (const Index3& v : voxels) {
    const auto b = uint64_t(block_of(v.i, v.j, v.k));
    blocks_[b >> 6] |= uint64_t(1) << (b & 63);
  }
  blocks_before_.resize(blocks_.size());
  uint64_t occupied_blocks = 0;
  for (size_t w = 0; w < blocks_.size(); ++w)
    blocks_before_[w] = uint32_t(occupied_blocks), occupied_blocks += uint64_t(__builtin_popcountll(blocks_[w]));
  if (occupied_blocks > UINT32_MAX) throw std::runtime_error("ray casting: more than 2^32 occupied blocks");
  bits_.assign(size_t(occupied_blocks) * 8, 0);
  keys_.resize(n_);
  for (size_t n = 0; n < n_; ++n) {
    const Index3& v = voxels[n];
    keys_[n] = (uint64_t(v.k - lo_[2]) * uint64_t(dim_[1]) + uint64_t(v.j - lo_[1])) * uint64_t(dim_[0]) +
               uint64_t(v.i - lo_[0]);
    int bit = 0;
    const size_t w = bit_word(uint64_t(block_of(v.i, v.j, v.k)), v.i, v.j, v.k, &bit);
    bits_[w] |= uint64_t(1) << bit;
  }
  order_.resize(n_);
  std::iota(order_.begin(), order_.end(), size_t(0));
  if (!std::is_sorted(keys_.begin(), keys_.end())) {
    std::sort(order_.begin(), order_.end(), [&](size_t a, size_t b) { return keys_[a] < keys_[b]; });
    std::vector<uint64_t> sorted(n_);
    for (size_t n = 0; n < n_; ++n) sorted[n] = keys_[order_[n]];
    keys_.swap(sorted);
  }
}

Vec3 VoxelScene::lo() const { return {double(lo_[0]) * h_, double(lo_[1]) * h_, double(lo_[2]) * h_}; }
Vec3 VoxelScene::hi() const {
  return {double(lo_[0] + dim_[0]) * h_, double(lo_[1] + dim_[1]) * h_, double(lo_[2] + dim_[2]) * h_};
}

int64_t VoxelScene::block_of(int64_t i, int64_t j, int64_t k) const {
  i = floor_div(i, kBlock) - blo_[0], j = floor_div(j, kBlock) - blo_[1], k = floor_div(k, kBlock) - blo_[2];
  if (i < 0 || j < 0 || k < 0 || i >= bdim_[0] || j >= bdim_[1] || k >= bdim_[2]) return -1;
  return (k * bdim_[1] + j) * bdim_[0] + i;
}

bool VoxelScene::occupied(int64_t i, int64_t j, int64_t k) const {
  if (i < lo_[0] || j < lo_[1] || k < lo_[2] || i >= lo_[0] + dim_[0] || j >= lo_[1] + dim_[1] || k >= lo_[2] + dim_[2])
    return false;
  const auto b = uint64_t(block_of(i, j, k));
  if (!((blocks_[b >> 6] >> (b & 63)) & 1)) return false;
  int bit = 0;
  const size_t w = bit_word(b, i, j, k, &bit);
  return (bits_[w] >> bit) & 1;
}

size_t VoxelScene::bit_word(uint64_t b, int64_t i, int64_t j, int64_t k, int* bit) const {
  const uint64_t rank =
      blocks_before_[b >> 6] + uint64_t(__builtin_popcountll(blocks_[b >> 6] & ((uint64_t(1) << (b & 63)) - 1)));
  const int64_t local = (k - floor_div(k, kBlock) * kBlock) * 64 + (j - floor_div(j, kBlock) * kBlock) * 8 +
                        (i - floor_div(i, kBlock) * kBlock);
  *bit = int(local & 63);
  return size_t(rank) * 8 + size_t(local >> 6);
}

bool VoxelScene::block_occupied(int64_t i, int64_t j, int64_t k) const {
  i -= blo_[0], j -= blo_[1], k -= blo_[2];
  if (i < 0 || j < 0 || k < 0 || i >= bdim_[0] || j >= bdim_[1] || k >= bdim_[2]) return false;
  uint64_t b = (uint64_t(k) * uint64_t(bdim_[1]) + uint64_t(j)) * uint64_t(bdim_[0]) + uint64_t(i);
  return (blocks_[b >> 6] >> (b & 63)) & 1;
}

size_t VoxelScene::find(uint64_t key) const {
  auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  return order_[size_t(it - keys_.begin())];
}

namespace {

// Walks the cells of edge `cs` (metres) with indices [lo, hi) per axis, cell n
// spanning [n * cs, (n + 1) * cs), from parameter t (where the ray is in or on
// the box; `axis` the face it entered through, -1 to locate every axis by
// floor) to t_end. visit(cell, t_in, axis_in) returns true to stop.
template <class Visit>
bool walk(const double O[3], const double D[3], double cs, const int64_t lo[3], const int64_t hi[3], double t,
          int axis, double t_end, Visit&& visit) {
  int64_t c[3], step[3];
  double tmax[3];
  for (int a = 0; a < 3; ++a) {
    int64_t cell;
    if (a == axis) cell = D[a] > 0 ? lo[a] : hi[a] - 1;
    else cell = int64_t(std::floor((O[a] + t * D[a]) / cs));
    cell = std::clamp(cell, lo[a], hi[a] - 1);
    c[a] = cell;
    if (D[a] > 0) step[a] = 1, tmax[a] = ((double(cell) + 1) * cs - O[a]) / D[a];
    else if (D[a] < 0) step[a] = -1, tmax[a] = (double(cell) * cs - O[a]) / D[a];
    else step[a] = 0, tmax[a] = std::numeric_limits<double>::infinity();
  }
  for (;;) {
    if (visit(c, t, axis)) return true;
    int a = tmax[0] < tmax[1] ? (tmax[0] < tmax[2] ? 0 : 2) : (tmax[1] < tmax[2] ? 1 : 2);
    t = tmax[a];
    if (t > t_end) return false;
    c[a] += step[a];
    if (c[a] < lo[a] || c[a] >= hi[a]) return false;
    // Recomputed from the cell, not accumulated: no drift along long rays.
    tmax[a] = (double(c[a] + (step[a] > 0 ? 1 : 0)) * cs - O[a]) / D[a];
    axis = a;
  }
}

}  // namespace

RayHit VoxelScene::cast(const Vec3& o, const Vec3& d, double t_start) const {
  RayHit r;
  if (!n_) return r;
  const double O[3] = {o.x, o.y, o.z}, D[3] = {d.x, d.y, d.z};
  const Vec3 L = lo(), H = hi();
  const double lo_m[3] = {L.x, L.y, L.z}, hi_m[3] = {H.x, H.y, H.z};
  // Slab intersection with the bounding box.
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  int entry_axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (D[a] == 0) {
      if (O[a] < lo_m[a] || O[a] >= hi_m[a]) return r;
      continue;
    }
    double ta = (lo_m[a] - O[a]) / D[a], tb = (hi_m[a] - O[a]) / D[a];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) t0 = ta, entry_axis = a;
    t1 = std::min(t1, tb);
  }
  // A later start is located by floor on every axis, as a walk from inside the box is.
  if (t_start > t0) t0 = t_start, entry_axis = -1;
  if (t0 > t1) return r;
  // Coarse blocks of kBlock^3 voxels first (empty space is skipped a block
  // at a time), then the voxels of each occupied block.
  const double B = double(kBlock) * h_;
  int64_t blo[3], bhi[3];
  for (int a = 0; a < 3; ++a) blo[a] = floor_div(lo_[a], kBlock), bhi[a] = floor_div(lo_[a] + dim_[a] - 1, kBlock) + 1;
  walk(O, D, B, blo, bhi, t0, -1, t1, [&](const int64_t* bc, double tb, int ab) {
    if (!block_occupied(bc[0], bc[1], bc[2])) return false;
    int64_t flo[3], fhi[3];
    // The first block is entered where the ray enters the bounding box.
    const double tin = std::max(tb, t0);
    const int ain = tb > t0 ? ab : entry_axis;
    for (int a = 0; a < 3; ++a) {
      flo[a] = std::max(bc[a] * kBlock, lo_[a]);
      fhi[a] = std::min(bc[a] * kBlock + kBlock, lo_[a] + dim_[a]);
    }
    return walk(O, D, h_, flo, fhi, tin, ain, t1, [&](const int64_t* c, double t, int a) {
      if (!occupied(c[0], c[1], c[2])) return false;
      uint64_t key = (uint64_t(c[2] - lo_[2]) * uint64_t(dim_[1]) + uint64_t(c[1] - lo_[1])) * uint64_t(dim_[0]) +
                     uint64_t(c[0] - lo_[0]);
      r.hit = true, r.t = t, r.index = find(key), r.axis = a < 0 ? 0 : a;
      return true;
    });
  });
  return r;
}

}  // namespace graspmap::io
