// The surface voxels' keys as an open-addressing hash table, for the lookup
// of every jaw ray's hit cell (SurfaceView::find): the table holds each
// voxel's index, so a lookup reads one or two slots and one key, where the
// sorted keys alone take a binary search of log2(surface) dependent loads.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/probe_core.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

class SurfaceHash {
 public:
  SurfaceHash() = default;
  // Slots: the smallest power of two at least twice the surface (at most
  // half full, so that a miss, a hit cell inside the material, ends after
  // about two probes): 8 to 16 bytes per surface voxel.
  explicit SurfaceHash(const Surface& s);
  // `s`'s view with this table; `s` must be the surface it was built from.
  SurfaceView view(const Surface& s) const;
  uint64_t bytes() const { return slots_.size() * sizeof(uint32_t); }
  bool empty() const { return slots_.empty(); }

 private:
  std::vector<uint32_t> slots_;
  int shift_ = 64;
};

}  // namespace graspmap
