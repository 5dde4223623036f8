// Ray casting against a set of voxels (the cells [i*h, (i+1)*h) of spec
// section 1), by a 3D digital differential analyser (Amanatides & Woo) over
// the voxels' bounding box in 8^3 blocks, skipping the empty ones. Only the
// occupied blocks hold their 512 bits (found by the rank of the block's bit
// in a bitset of all blocks), so memory follows the voxels, not the box: a
// surface of 2 M voxels in a box of 3.2 G cells takes about 10 MB, not the
// 400 MB of a dense bitset. Used by the map pictures
// (plugins/exporters/png.cpp) and by `graspmap depthmap`. Deterministic and
// thread-safe for concurrent casts.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap::io {

struct RayHit {
  bool hit = false;
  double t = 0;        // origin + t * dir is the entry point into the voxel
  size_t index = 0;    // position of the voxel in the constructor's list
  int axis = 0;        // axis of the face the ray entered through (0 x, 1 y, 2 z)
};

class VoxelScene {
 public:
  // Throws std::runtime_error when the bitset of the bounding box's blocks
  // would exceed `max_bytes`.
  VoxelScene(const std::vector<Index3>& voxels, double leaf, uint64_t max_bytes = uint64_t(2) << 30);
  // First voxel along origin + t*dir, t > 0 (dir need not be unit: t is in
  // units of dir). A ray starting inside a voxel hits it at t = 0. The walk
  // begins at t_start: where the ray meets no voxel before t_start (and none
  // within a voxel of it), the hit is bit for bit the one of a walk from 0,
  // since the walk's state past a cell boundary is a function of the cell.
  RayHit cast(const Vec3& origin, const Vec3& dir, double t_start = 0) const;
  double leaf() const { return h_; }
  Vec3 lo() const;   // metres: corner of the bounding box
  Vec3 hi() const;
  bool empty() const { return n_ == 0; }

 private:
  static constexpr int64_t kBlock = 8;  // voxels per coarse block edge
  static int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
  bool occupied(int64_t i, int64_t j, int64_t k) const;
  bool block_occupied(int64_t i, int64_t j, int64_t k) const;
  int64_t blo_[3] = {0, 0, 0}, bdim_[3] = {0, 0, 0};
  std::vector<uint64_t> blocks_;       // one bit per block of the box, x fastest
  std::vector<uint32_t> blocks_before_;  // occupied blocks in the words of blocks_ before each
  double h_;
  int64_t lo_[3] = {0, 0, 0}, dim_[3] = {0, 0, 0};
  size_t n_ = 0;
  std::vector<uint64_t> bits_;  // 8 words per occupied block, in block order: bit (k%8)*64 + (j%8)*8 + i%8
  // Linear index of the block holding voxel (i, j, k) (absolute indices), or
  // -1 outside the box's blocks.
  int64_t block_of(int64_t i, int64_t j, int64_t k) const;
  // The word of bits_ holding voxel (i, j, k) of occupied block b, and its bit.
  size_t bit_word(uint64_t b, int64_t i, int64_t j, int64_t k, int* bit) const;
  std::vector<uint64_t> keys_;    // linear keys, ascending
  std::vector<size_t> order_;     // position in the input of keys_[n]
  size_t find(uint64_t key) const;
};

}  // namespace graspmap::io
