#include "graspmap/surface.hpp"

#include <algorithm>

namespace graspmap {

int64_t Surface::find(const OccupancyGrid& g, int32_t i, int32_t j, int32_t k) const {
  if (!g.in_bounds(i, j, k)) return -1;
  uint64_t key = g.linear(i, j, k);
  auto it = std::lower_bound(keys.begin(), keys.end(), key);
  if (it == keys.end() || *it != key) return -1;
  return int64_t(it - keys.begin());
}

Surface extract_surface(const OccupancyGrid& g) {
  const GridShape& s = g.shape();
  const int64_t wpr = s.words_per_row();
  Surface out;
  std::vector<uint64_t> interior(static_cast<size_t>(wpr));
  const std::vector<uint64_t> zero(size_t(wpr), 0u);
  for (int64_t dk = 0; dk < s.nz; ++dk)
    for (int64_t dj = 0; dj < s.ny; ++dj) {
      const uint64_t* r = g.row_local(dj, dk);
      bool any = false;
      for (int64_t w = 0; w < wpr; ++w) any |= r[w] != 0;
      if (!any) continue;
      std::fill(interior.begin(), interior.end(), ~uint64_t(0));
      for (int64_t ek = dk - 1; ek <= dk + 1; ++ek)
        for (int64_t ej = dj - 1; ej <= dj + 1; ++ej) {
          const uint64_t* n = (ek < 0 || ek >= s.nz || ej < 0 || ej >= s.ny) ? zero.data()
                                                                              : g.row_local(ej, ek);
          for (int64_t w = 0; w < wpr; ++w) {
            // Neighbour i-1 shifted up, i+1 shifted down, carrying across words.
            uint64_t left = (n[w] << 1) | (w > 0 ? n[w - 1] >> 63 : 0u);
            uint64_t right = (n[w] >> 1) | (w + 1 < wpr ? n[w + 1] << 63 : 0u);
            interior[size_t(w)] &= n[w] & left & right;
          }
        }
      for (int64_t w = 0; w < wpr; ++w) {
        uint64_t surf = r[w] & ~interior[size_t(w)];
        while (surf) {
          int b = __builtin_ctzll(surf);
          surf &= surf - 1;
          int64_t di = w * 64 + b;
          Index3 v{int32_t(s.min.i + di), int32_t(s.min.j + dj), int32_t(s.min.k + dk)};
          out.voxels.push_back(v);
          out.keys.push_back((uint64_t(dk) * uint64_t(s.ny) + uint64_t(dj)) * uint64_t(s.nx) +
                             uint64_t(di));
        }
      }
    }
  return out;
}

}  // namespace graspmap
