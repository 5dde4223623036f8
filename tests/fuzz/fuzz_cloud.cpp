// Point-cloud files through the cloud reader's path: io::load_clouds (PCL,
// extension GRASPMAP_FUZZ_EXT) with outlier removal off, then
// io::voxelize_points at a leaf that keeps the run count small. Invariants:
// accepted points are finite; the voxel count equals the runs' total.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "graspmap/io/cloud.hpp"

using namespace graspmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static fuzz::ScratchFile scratch(GRASPMAP_FUZZ_EXT);
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  io::CloudOptions opt;
  opt.sor_k = 0;  // PCL's k-d tree is not the parser under test
  io::CloudResult r;
  try {
    r = io::load_clouds({scratch.write(bytes)}, opt);
  } catch (const std::exception&) {
    return 0;
  }
  double lo = INFINITY, hi = -INFINITY;
  for (const Vec3& p : r.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) fuzz::broken("a non-finite point was accepted");
    lo = std::min({lo, p.x, p.y, p.z});
    hi = std::max({hi, p.x, p.y, p.z});
  }
  if (r.points.empty()) return 0;
  const double leaf = hi > lo ? (hi - lo) / 32 : 1;
  if (!(leaf > 0) || !std::isfinite(leaf) || (hi - lo) / leaf > 64) return 0;
  uint64_t runs_total = 0;
  try {
    const uint64_t n = io::voxelize_points(r.points, leaf, [&](const Index3&, uint32_t len) {
      if (len == 0) fuzz::broken("an empty run");
      runs_total += len;
    });
    if (n != runs_total) fuzz::broken("voxelize_points' count differs from its runs");
  } catch (const std::exception&) {
  }
  return 0;
}
