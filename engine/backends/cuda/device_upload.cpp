// The device-independent half of the cuda backend's data: the grid's
// upload, and the surface read from a device's mask.
#include "backends/cuda/sweep_device.hpp"

namespace graspmap {

SweepUpload grid_upload(const Grid& g) {
  SweepUpload u;
  u.leaf = g.leaf();
  g.visit([&](const auto& x) {
    using G = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<G, OccupancyGrid>) {
      u.sparse = false;
      u.dense = x.view();
      u.nwords = x.words().size();
    } else {
      u.sparse = true;
      u.sparse_view = x.view();
      u.nwords = x.words().size();
      u.ntop = x.top().size();
    }
  });
  return u;
}

Surface surface_from_mask(const SweepUpload& u, const std::vector<uint64_t>& mask) {
  SweepPointers p;
  p.words = mask.data();
  p.top = u.sparse ? u.sparse_view.top : nullptr;
  Surface out;
  // The mask read through the grid's own view type: its rows in voxel order.
  visit_grid_view(u, p, [&](const auto& m) {
    const GridShape& s = m.shape();
    const int64_t wpr = s.words_per_row();
    for (int64_t dk = 0; dk < s.nz; ++dk)
      for (int64_t dj = 0; dj < s.ny; ++dj) {
        const auto row = m.row_in_layer(m.layer_local(dk), dj);
        for (int64_t w = 0; w < wpr; ++w)
          for (uint64_t x = row_word(row, w); x; x &= x - 1) {
            const int64_t di = w * 64 + lowest_bit(x);
            out.voxels.push_back({int32_t(s.min.i + di), int32_t(s.min.j + dj), int32_t(s.min.k + dk)});
            out.keys.push_back((uint64_t(dk) * uint64_t(s.ny) + uint64_t(dj)) * uint64_t(s.nx) + uint64_t(di));
          }
      }
  });
  return out;
}

}  // namespace graspmap
