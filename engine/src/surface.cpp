#include "graspmap/surface.hpp"

#include "graspmap/probe_core.hpp"

#include <omp.h>

#include <algorithm>
#include <vector>

#include "graspmap/core/parallel_error.hpp"
#include "prepare_passes.hpp"

namespace graspmap {

int64_t Surface::find_in(const GridShape& g, int32_t i, int32_t j, int32_t k) const {
  return SurfaceView{keys.data(), uint64_t(keys.size()), normals.data()}.find(g, i, j, k);
}

namespace surface_internal {

// Word by word, only where the row holds an occupied voxel: a voxel is
// interior when its 26 neighbours are, i.e. when bit i is set in each of the
// nine neighbouring rows shifted by -1, 0 and +1 (carrying across words; a
// row outside the grid is empty). The cost follows the occupied words, not
// the bounding box: a long, mostly empty row costs one read per word.
// Layers k0 .. k1 - 1 (local), appended to `out` in voxel order.
template <class G>
void extract_layers(const G& g, int64_t k0, int64_t k1, Surface& out) {
  using Row = typename G::Row;
  const GridShape& s = g.shape();
  const int64_t wpr = s.words_per_row();
  Row nb[9];
  for (int64_t dk = k0; dk < k1; ++dk)
    for (int64_t dj = 0; dj < s.ny; ++dj) {
      const Row r = g.row_local(dj, dk);
      bool have_nb = false;
      for (int64_t w = 0; w < wpr; ++w) {
        const uint64_t x = row_word(r, w);
        if (!x) continue;
        if (!have_nb) {
          int q = 0;
          for (int64_t ek = dk - 1; ek <= dk + 1; ++ek)
            for (int64_t ej = dj - 1; ej <= dj + 1; ++ej)
              nb[q++] = (ek < 0 || ek >= s.nz || ej < 0 || ej >= s.ny) ? Row{} : g.row_local(ej, ek);
          have_nb = true;
        }
        uint64_t surf = surface_bits(nb, w, wpr, x);
        while (surf) {
          int b = __builtin_ctzll(surf);
          surf &= surf - 1;
          int64_t di = w * 64 + b;
          Index3 v{int32_t(s.min.i + di), int32_t(s.min.j + dj), int32_t(s.min.k + dk)};
          out.voxels.push_back(v);
          out.keys.push_back((uint64_t(dk) * uint64_t(s.ny) + uint64_t(dj)) * uint64_t(s.nx) + uint64_t(di));
        }
      }
    }
}

}  // namespace surface_internal

// The layers cut into consecutive parts, each extracted on its own by the
// run's threads and joined in part order: the voxel order, whatever the
// thread count. One thread, or a small grid, extracts straight into the result.
template <class G>
Surface extract_surface(const G& g) {
  using surface_internal::extract_layers;
  const int64_t nz = g.shape().nz;
  const int threads = omp_get_max_threads();
  Surface out;
  if (threads <= 1 || nz < 2 || !prepare_passes::on_threads(g.bytes())) {
    extract_layers(g, 0, nz, out);
    return out;
  }
  const int64_t parts = std::min<int64_t>(nz, int64_t(threads) * 8);
  std::vector<Surface> part(static_cast<size_t>(parts));
  ParallelError error;  // parallel_error.hpp: a failed allocation leaves the region as an exception
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t p = 0; p < parts; ++p)
    if (!error.skips(p))
      error.run(p, [&] { extract_layers(g, nz * p / parts, nz * (p + 1) / parts, part[size_t(p)]); });
  error.rethrow();
  std::vector<size_t> first(size_t(parts) + 1, 0);
  for (int64_t p = 0; p < parts; ++p) first[size_t(p) + 1] = first[size_t(p)] + part[size_t(p)].voxels.size();
  out.voxels.resize(first.back());
  out.keys.resize(first.back());
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t p = 0; p < parts; ++p) {
    const Surface& q = part[size_t(p)];
    std::copy(q.voxels.begin(), q.voxels.end(), out.voxels.begin() + ptrdiff_t(first[size_t(p)]));
    std::copy(q.keys.begin(), q.keys.end(), out.keys.begin() + ptrdiff_t(first[size_t(p)]));
  }
  return out;
}

template Surface extract_surface<OccupancyGrid>(const OccupancyGrid&);
template Surface extract_surface<SparseGrid>(const SparseGrid&);

Surface extract_surface(const Grid& g) {
  return g.visit([](const auto& x) { return extract_surface(x); });
}

}  // namespace graspmap
