#include "graspmap/fragile.hpp"

#include "graspmap/candidate_frames.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/sweep.hpp"

namespace graspmap {

namespace fragile_internal {

// Whether some voxel of `fragile` lies in box b posed at f: every centre of
// the box's index range tested with box_contains.
template <class G>
bool box_holds_brute_force(const G& fragile, const Box& b, const Frame& f, double h, double eps) {
  const IndexRange r = box_index_range(b, f, h, eps);
  for (int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
    for (int64_t j = r.lo[1]; j <= r.hi[1]; ++j)
      for (int64_t i = r.lo[0]; i <= r.hi[0]; ++i) {
        if (!fragile.in_bounds(int32_t(i), int32_t(j), int32_t(k))) continue;
        if (!fragile.occupied(int32_t(i), int32_t(j), int32_t(k))) continue;
        if (box_contains(b, f, eps, voxel_centre(int32_t(i), h), voxel_centre(int32_t(j), h),
                         voxel_centre(int32_t(k), h)))
          return true;
      }
  return false;
}

template <class G>
bool touches_brute_force(const G& fragile, const ProbeSetup& setup, const Frame& f) {
  const BoxSet& s = setup.boxes;
  if (box_holds_brute_force(fragile, s.region, f, s.leaf, s.eps)) return true;
  for (uint32_t b = 0; b < s.nbody; ++b)
    if (box_holds_brute_force(fragile, s.body[b], f, s.leaf, s.eps)) return true;
  return false;
}

template <class G>
void mark(const G& fragile, const Surface& s, const ProbeSetup& setup, const std::vector<uint32_t>& voxels,
          uint32_t R, double standoff, int threads, FragileCount how, std::vector<uint8_t>& out) {
  const BrickIndex bricks(fragile);
  const FastProbeOptions opt(&bricks);
  for_each_candidate_frame(s, fragile.leaf(), voxels, R, standoff, threads, [&](size_t c, const Frame& f) {
    bool hit;
    if (how == FragileCount::BruteForce) {
      hit = touches_brute_force(fragile, setup, f);
    } else {
      gm_probes p{};
      probe_fast(fragile, s, setup, f, p, nullptr, opt);
      hit = p.region_occupied + p.collisions > 0;
    }
    out[c] = hit ? 1 : 0;
  });
}

}  // namespace fragile_internal

Grid fragile_grid(const Grid& occupancy, const std::vector<Index3>& voxels) {
  return occupancy.visit([&](const auto& g) {
    auto f = std::decay_t<decltype(g)>::blank_like(g);
    for (const Index3& x : voxels)
      if (g.in_bounds(x.i, x.j, x.k) && g.occupied(x.i, x.j, x.k)) f.set(x.i, x.j, x.k);
    return Grid(std::move(f));
  });
}

std::vector<uint8_t> fragile_candidates(const Grid& fragile, const Surface& s, const Gripper& g,
                                        const std::vector<uint32_t>& voxels, uint32_t rolls, double standoff,
                                        int threads, FragileCount how) {
  const ProbeSetup setup = make_probe_setup(g, fragile.leaf(), GM_NEEDS_REGION | GM_NEEDS_BODY);
  std::vector<uint8_t> out(voxels.size() * size_t(rolls), 0);
  fragile.visit([&](const auto& fg) {
    fragile_internal::mark(fg, s, setup, voxels, rolls, standoff, resolve_threads(threads), how, out);
  });
  return out;
}

}  // namespace graspmap
