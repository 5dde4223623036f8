#include "graspmap/surface_hash.hpp"

#include <stdexcept>
#include <string>

#include "graspmap/probes.hpp"

namespace graspmap {

SurfaceHash::SurfaceHash(const Surface& s) {
  const uint64_t n = s.keys.size();
  if (n == 0) return;
  // Slot values are index + 1 in 32 bits, as gm_ray::surface_index is.
  if (n >= UINT32_MAX) throw std::length_error("surface of " + std::to_string(n) + " voxels: beyond 32-bit indices");
  int bits = 1;
  while ((uint64_t(1) << bits) < 2 * n) ++bits;
  shift_ = 64 - bits;
  slots_.assign(size_t(1) << bits, 0u);
  const uint64_t mask = slots_.size() - 1;
  for (uint64_t v = 0; v < n; ++v) {
    uint64_t q = surface_slot(s.keys[v], shift_);
    while (slots_[q] != 0) q = (q + 1) & mask;
    slots_[q] = uint32_t(v + 1);
  }
}

SurfaceView SurfaceHash::view(const Surface& s) const {
  SurfaceView v = surface_view(s);
  if (!slots_.empty()) {
    v.slots = slots_.data();
    v.slot_shift = shift_;
  }
  return v;
}

}  // namespace graspmap
