#include "graspmap/corridor.hpp"

#include "graspmap/candidate_frames.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/sweep.hpp"

namespace graspmap {

namespace corridor_internal {

bool in_any(const std::vector<Box>& boxes, size_t end, const Frame& f, double eps, double x, double y, double z) {
  for (size_t b = 0; b < end; ++b)
    if (box_contains(boxes[b], f, eps, x, y, z)) return true;
  return false;
}

// Every centre of each swept box's index range, counted in the first swept
// box that holds it, when it is occupied and in no posed body box nor the region.
template <class G>
uint32_t count_brute_force(const G& grid, const Gripper& posed, const Gripper& swept, const Frame& f, double h) {
  const double eps = 1e-6 * h;
  const std::vector<Box> region{posed.region()};
  uint32_t n = 0;
  for (size_t b = 0; b < swept.body.size(); ++b) {
    const IndexRange r = box_index_range(swept.body[b], f, h, eps);
    for (int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
      for (int64_t j = r.lo[1]; j <= r.hi[1]; ++j)
        for (int64_t i = r.lo[0]; i <= r.hi[0]; ++i) {
          if (!grid.in_bounds(int32_t(i), int32_t(j), int32_t(k))) continue;
          if (!grid.occupied(int32_t(i), int32_t(j), int32_t(k))) continue;
          const double x = voxel_centre(int32_t(i), h), y = voxel_centre(int32_t(j), h),
                       z = voxel_centre(int32_t(k), h);
          if (!box_contains(swept.body[b], f, eps, x, y, z) || in_any(swept.body, b, f, eps, x, y, z)) continue;
          if (in_any(posed.body, posed.body.size(), f, eps, x, y, z) || in_any(region, 1, f, eps, x, y, z)) continue;
          ++n;
        }
  }
  return n;
}

template <class G>
void count_all(const G& grid, const Surface& s, const Gripper& posed, const Gripper& swept,
               const std::vector<uint32_t>& voxels, uint32_t R, double standoff, int threads, CorridorCount how,
               std::vector<uint32_t>& out) {
  const double h = grid.leaf();
  const ProbeSetup at_pose = make_probe_setup(posed, h, GM_NEEDS_REGION | GM_NEEDS_BODY);
  const ProbeSetup swept_back = make_probe_setup(swept, h, GM_NEEDS_REGION | GM_NEEDS_BODY);
  const BrickIndex bricks(grid);
  const FastProbeOptions opt(&bricks);
  for_each_candidate_frame(s, h, voxels, R, standoff, threads, [&](size_t c, const Frame& f) {
    if (how == CorridorCount::BruteForce) {
      out[c] = count_brute_force(grid, posed, swept, f, h);
      return;
    }
    // The swept boxes hold the posed ones, so the difference of the two
    // collision counts is what lies in the swept volume alone.
    gm_probes p{}, q{};
    probe_fast(grid, s, at_pose, f, p, nullptr, opt);
    probe_fast(grid, s, swept_back, f, q, nullptr, opt);
    out[c] = q.collisions - p.collisions;
  });
}

}  // namespace corridor_internal

Gripper swept_back_gripper(const Gripper& g, double clearance) {
  Gripper out = g;
  for (Box& b : out.body) b.lo.y -= clearance;
  return out;
}

std::vector<uint32_t> corridor_counts(const Grid& occupancy, const Surface& s, const Gripper& g, double clearance,
                                      const std::vector<uint32_t>& voxels, uint32_t rolls, double standoff,
                                      int threads, CorridorCount how) {
  const Gripper swept = swept_back_gripper(g, clearance);
  std::vector<uint32_t> out(voxels.size() * size_t(rolls), 0);
  occupancy.visit([&](const auto& grid) {
    corridor_internal::count_all(grid, s, g, swept, voxels, rolls, standoff, resolve_threads(threads), how, out);
  });
  return out;
}

}  // namespace graspmap
