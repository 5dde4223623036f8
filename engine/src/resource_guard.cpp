#include "graspmap/resource_guard.hpp"

#include <sys/statvfs.h>

#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "graspmap/grid.hpp"
#include "graspmap/core/parallel_error.hpp"
#include "graspmap/probes.hpp"

namespace graspmap {

namespace {

// a*b + c, saturating: estimates for absurd requests must not wrap.
uint64_t mul_add(uint64_t a, uint64_t b, uint64_t c) {
  const uint64_t max = std::numeric_limits<uint64_t>::max();
  if (b != 0 && a > (max - c) / b) return max;
  return a * b + c;
}

}  // namespace

uint64_t sweep_memory_bytes(uint64_t candidates, size_t metrics) {
  // Terms, one double per metric, and the best-grasp ordering (an index and
  // a score per positive candidate, at most every one).
  return mul_add(candidates, sizeof(ProbeTerms) + 8u * metrics + 16u, 0);
}

uint64_t output_bytes_estimate(uint64_t map_voxels, uint32_t rolls, uint32_t top) {
  // map.ply: float xyz, double normal, double score, uchar roll, R doubles,
  // uchar rgb per vertex, and a header of comment lines. map.ot: 8 bytes per
  // node (float log-odds, rgb, child mask), about 2.5 nodes per surface voxel
  // once the inner nodes are counted, at least 16 per isolated voxel's path
  // (bounded by the ply's share here). grasps.json: about 1.5 KiB per grasp.
  const uint64_t ply = mul_add(map_voxels, 48u + 8u * uint64_t(rolls), 16384u);
  const uint64_t ot = mul_add(map_voxels, 24u, 4096u);
  const uint64_t json = mul_add(top, 1536u, 16384u);
  const uint64_t max = std::numeric_limits<uint64_t>::max();
  if (ply > max - ot || ply + ot > max - json) return max;
  return ply + ot + json;
}

uint64_t free_disk_bytes(const std::string& folder) {
  std::string p = folder.empty() ? "." : folder;
  for (;;) {
    struct statvfs vs;
    if (::statvfs(p.c_str(), &vs) == 0) return mul_add(uint64_t(vs.f_bavail), uint64_t(vs.f_frsize), 0);
    // Not there yet: ask its parent (the folder will be created there).
    while (p.size() > 1 && p.back() == '/') p.pop_back();
    const std::string::size_type slash = p.rfind('/');
    if (slash == std::string::npos) {
      if (p == ".") return std::numeric_limits<uint64_t>::max();
      p = ".";
    } else if (slash == 0) {
      if (p == "/") return std::numeric_limits<uint64_t>::max();
      p = "/";
    } else {
      p = p.substr(0, slash);
    }
  }
}

std::string disk_space_error(uint64_t need, uint64_t free_bytes, const std::string& folder) {
  if (need <= free_bytes) return "";
  return "the outputs need about " + format_bytes(need) + " but only " + format_bytes(free_bytes) +
         " is free on the disk of output folder '" + folder + "'";
}

DiskSpaceShort::DiskSpaceShort(uint64_t n, uint64_t f, std::string dir)
    : std::runtime_error(disk_space_error(n, f, dir)), need(n), free_bytes(f), folder(std::move(dir)) {}

void guard_plan_resources(uint64_t candidates, uint64_t map_voxels, uint32_t rolls, uint32_t top,
                          size_t metrics, const std::string& out_dir) {
  require_memory(sweep_memory_bytes(candidates, metrics),
                 "scoring " + std::to_string(candidates) + " candidates with " + std::to_string(metrics) +
                     " metric(s)");
  const uint64_t one = output_bytes_estimate(map_voxels, rolls, top);
  const uint64_t need = metrics != 0 && one > std::numeric_limits<uint64_t>::max() / metrics
                            ? std::numeric_limits<uint64_t>::max()
                            : one * metrics;
  const uint64_t free_bytes = free_disk_bytes(out_dir);
  if (need > free_bytes) throw DiskSpaceShort(need, free_bytes, out_dir);
}

}  // namespace graspmap
