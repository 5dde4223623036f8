// The reference probes (--backend reference): every centre of each box's
// bounding range looked up through an occupancy oracle and tested with
// box_contains, one by one, with none of the fast path's shortcuts. It
// shares box_contains, walk_segment and the ray set-up with the fast path
// (probes.hpp), and the tests require identical terms.
#pragma once

#include "graspmap/probes.hpp"

namespace graspmap {

// The plain, slow path: every centre of each box's bounding range is looked
// up through `occupied` (one liboctomap search each with OctreeOracle) and
// then tested with box_contains, one by one, as the 2021 engine walked its
// octree; rays make one lookup per visited cell (`g` only for the surface
// lookup of a hit cell).
template <class G, class Occupied>
void probe_reference(const G& g, const Surface& s, const ProbeSetup& setup,
                     const Frame& f, Occupied&& occupied, gm_probes& out, gm_ray* rays) {
  out = gm_probes{};
  const double h = setup.leaf, eps = setup.eps;
  const BoxSet& bs = setup.boxes;  // nbody is 0 unless GM_NEEDS_BODY
  auto scan = [&](const Box& b, bool is_region) {
    IndexRange r = box_index_range(b, f, h, eps);
    for (int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
      for (int64_t j = r.lo[1]; j <= r.hi[1]; ++j)
        for (int64_t i = r.lo[0]; i <= r.hi[0]; ++i) {
          const double qx = voxel_centre(int32_t(i), h), qy = voxel_centre(int32_t(j), h),
                       qz = voxel_centre(int32_t(k), h);
          // Search first, as the octree-walking engine did: every centre of
          // the bounding box costs one lookup, inside the box or not.
          const bool occ = occupied(int32_t(i), int32_t(j), int32_t(k));
          if (!box_contains(b, f, eps, qx, qy, qz)) continue;
          if (is_region) {
            ++out.region_total;
            if (occ) ++out.region_occupied;
            continue;
          }
          // Body: outside the region, and counted by the first box holding it.
          if (box_contains(bs.region, f, eps, qx, qy, qz)) continue;
          bool earlier = false;
          for (uint32_t e = 0; e < bs.nbody; ++e) {
            if (&bs.body[e] == &b) break;
            if (box_contains(bs.body[e], f, eps, qx, qy, qz)) {
              earlier = true;
              break;
            }
          }
          if (!earlier && occ) ++out.collisions;
        }
  };
  scan(bs.region, true);
  for (uint32_t b = 0; b < bs.nbody; ++b) scan(bs.body[b], false);
  if (setup.rays()) probe_rays(s, g, setup, f, occupied, out, rays);
}

}  // namespace graspmap
