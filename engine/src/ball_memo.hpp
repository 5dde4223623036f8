// The estimator's memo of recent balls (normals.cpp): private to the engine.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "graspmap/normals.hpp"

namespace graspmap::normal_memo {

// The normals of the balls a thread has seen lately, by their bits: the
// normal is a function of the ball's bits alone (ball_normal), and along a
// flat face, an edge or a panel most voxels' balls repeat one of a few
// patterns, so a remembered one gives the same bits without the fits.
// Direct-mapped on a hash of the bits, every bit compared on a hit.
class BallMemo {
 public:
  explicit BallMemo(const NormalTableData& t);

  // The remembered normal of the ball (occ, srf), or null; keep() then
  // remembers this ball's normal.
  const Vec3* find(const uint64_t* occ, const uint64_t* srf);
  void keep(const Vec3& n);

 private:
  // The slots' keys take about half a core's L2 cache: 512 slots at radius
  // 5, where 64 found 5% fewer of the satellite's repeated balls.
  static constexpr size_t kKeyBytes = size_t(512) << 10;
  const std::vector<uint16_t>& rows_;
  int side_;       // bits of a cube row
  bool one_word_;  // a row's occ and srf bits share one key word (2 side <= 64)
  int slot_bits_;  // 2^slot_bits_ slots, 16 to 1024
  std::vector<uint64_t> key_, keys_, hash_;
  std::vector<Vec3> normal_;
  uint64_t hash_now_ = 0;  // find()'s ball: its hash and slot, for keep()
  size_t slot_now_ = 0;
};

inline BallMemo::BallMemo(const NormalTableData& t)
    : rows_(t.ball_rows),
      side_(t.view.side),
      one_word_(2 * side_ <= 64),
      slot_bits_(4),
      key_((one_word_ ? 1 : 2) * rows_.size()) {
  while (slot_bits_ < 10 && (size_t(2) << slot_bits_) * key_.size() * 8 <= kKeyBytes) ++slot_bits_;
  keys_.resize(key_.size() << slot_bits_);
  hash_.resize(size_t(1) << slot_bits_);
  normal_.resize(size_t(1) << slot_bits_);
}

inline const Vec3* BallMemo::find(const uint64_t* occ, const uint64_t* srf) {
  // The key: the ball's rows only, a row's two bit sets in one word where
  // they fit. The hash: a sum of independently mixed words, no chain of
  // multiplies.
  uint64_t h = 0;
  auto mix = [&h](uint64_t word, size_t w) { h += (word ^ (w * 0x9E3779B97F4A7C15ull)) * 0xD6E8FEB86659FD93ull; };
  if (one_word_) {
    for (size_t q = 0; q < rows_.size(); ++q) mix(key_[q] = occ[rows_[q]] | (srf[rows_[q]] << side_), q);
  } else {
    for (size_t q = 0; q < rows_.size(); ++q) {
      mix(key_[2 * q] = occ[rows_[q]], 2 * q);
      mix(key_[2 * q + 1] = srf[rows_[q]], 2 * q + 1);
    }
  }
  h = (h ^ (h >> 29)) * 0xBF58476D1CE4E5B9ull;
  h |= 1u;  // 0 marks an empty slot
  hash_now_ = h;
  slot_now_ = size_t(h >> (64 - slot_bits_));
  if (hash_[slot_now_] != h) return nullptr;
  const auto stored = keys_.begin() + std::ptrdiff_t(slot_now_ * key_.size());
  return std::equal(key_.begin(), key_.end(), stored) ? &normal_[slot_now_] : nullptr;
}

inline void BallMemo::keep(const Vec3& n) {
  std::copy(key_.begin(), key_.end(), keys_.begin() + std::ptrdiff_t(slot_now_ * key_.size()));
  hash_[slot_now_] = hash_now_;
  normal_[slot_now_] = n;
}

}  // namespace graspmap::normal_memo
