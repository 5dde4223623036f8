// The estimator's memo of recent balls (normals.cpp): private to the engine.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "graspmap/normals.hpp"

namespace graspmap::normal_memo {

// The normals of the balls a thread has seen lately, by their bits: the
// normal is a function of the ball's bits alone (ball_normal), and along a
// flat face, an edge or a panel most voxels' balls repeat one of a few
// patterns, so a remembered one gives the same bits without the fits.
// Direct-mapped on a hash of the bits, every word compared on a hit.
class BallMemo {
 public:
  explicit BallMemo(const NormalTableData& t)
      : rows_(t.ball_rows), words_(2 * rows_.size()), keys_(kSlots * words_), hash_(kSlots), normal_(kSlots) {}

  // The remembered normal of the ball (occ, srf), or null; `slot` is where
  // keep() puts it.
  const Vec3* find(const uint64_t* occ, const uint64_t* srf, size_t& slot) {
    // A sum of independently mixed rows: no chain of multiplies.
    uint64_t h = 0;
    for (size_t q = 0; q < rows_.size(); ++q)
      h += ((occ[rows_[q]] + q) ^ (srf[rows_[q]] * 0x9E3779B97F4A7C15ull)) * 0xD6E8FEB86659FD93ull;
    h = (h ^ (h >> 29)) * 0xBF58476D1CE4E5B9ull;
    h |= 1u;  // 0 marks an empty slot
    slot = size_t(h >> 58);
    hash_now_ = h;
    return hash_[slot] == h && same(&keys_[slot * words_], occ, srf) ? &normal_[slot] : nullptr;
  }
  void keep(size_t slot, const uint64_t* occ, const uint64_t* srf, const Vec3& n) {
    uint64_t* key = &keys_[slot * words_];
    for (size_t q = 0; q < rows_.size(); ++q) {
      key[2 * q] = occ[rows_[q]];
      key[2 * q + 1] = srf[rows_[q]];
    }
    hash_[slot] = hash_now_;
    normal_[slot] = n;
  }

 private:
  static constexpr size_t kSlots = 64;  // the slot is the hash's top 6 bits: 83 KiB of keys at radius 5
  bool same(const uint64_t* key, const uint64_t* occ, const uint64_t* srf) const {
    for (size_t q = 0; q < rows_.size(); ++q)
      if (key[2 * q] != occ[rows_[q]] || key[2 * q + 1] != srf[rows_[q]]) return false;
    return true;
  }
  const std::vector<uint16_t>& rows_;
  size_t words_;
  std::vector<uint64_t> keys_, hash_;
  std::vector<Vec3> normal_;
  uint64_t hash_now_ = 0;  // find()'s hash, for keep()
};

}  // namespace graspmap::normal_memo
