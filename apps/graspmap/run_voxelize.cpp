// `graspmap voxelize INPUT --leaf H | --voxels N -o OUT.bt`: a mesh or cloud
// through its reader plugin, written as an OctoMap .bt (by key, spec section
// 1) that liboctomap and octovis read. What binvox + binvox2bt did.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "graspmap/grid.hpp"
#include "graspmap/io/octree_write.hpp"
#include "graspmap/core/text.hpp"
#include "graspmap/plan/target_sources.hpp"
#include "request.hpp"

namespace graspmap::app {

int run_voxelize(const RunOptions& o) {
  if (o.output.size() < 4 || o.output.compare(o.output.size() - 3, 3, ".bt") != 0)
    throw std::runtime_error("-o '" + o.output + "': voxelize writes an OctoMap binary tree; name it *.bt");
  if (!std::isnan(o.leaf) && !(o.leaf > 0 && std::isfinite(o.leaf)))
    throw std::runtime_error("--leaf must be a finite number > 0 (metres)");
  auto t0 = std::chrono::steady_clock::now();
  PluginRegistry reg;
  reg.discover(o.plugin_dirs);
  report_plugin_notes(reg, o.quiet);
  LoadedTargets lt = load_targets(reg, target_sources(o), nullptr);
  double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  uint64_t n = 0;
  for (const VoxelBox& b : lt.set.boxes) n += uint64_t(b.size[0]) * b.size[1] * b.size[2];
  require_memory(n * sizeof(Index3) * 2, "the voxel list of '" + lt.source + "' (" + std::to_string(n) + " voxels)");
  std::vector<Index3> voxels;
  voxels.reserve(n);
  for (const VoxelBox& b : lt.set.boxes)
    for (uint32_t k = 0; k < b.size[2]; ++k)
      for (uint32_t j = 0; j < b.size[1]; ++j)
        for (uint32_t i = 0; i < b.size[0]; ++i)
          voxels.push_back({b.min.i + int32_t(i), b.min.j + int32_t(j), b.min.k + int32_t(k)});
  VoxelSet().boxes.swap(lt.set.boxes);
  // Several inputs merged without registration overlap where the views do: a
  // voxel seen twice is one voxel (the count printed is of distinct voxels).
  if (o.targets.size() > 1) {
    std::sort(voxels.begin(), voxels.end(), in_voxel_order);
    voxels.erase(std::unique(voxels.begin(), voxels.end()), voxels.end());
  }
  io::write_binary_octree(o.output, lt.set.leaf, voxels);
  double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.quiet) {
    std::printf("input    %s (reader %s)\n", lt.source.c_str(), lt.reader.c_str());
    std::printf("leaf     %s m\n", exact_text(lt.set.leaf).c_str());
    std::printf("voxels   %llu occupied", (unsigned long long)voxels.size());
    auto it = lt.set.info.find("shell_voxels");
    if (it != lt.set.info.end()) std::printf(", %s shell (surface passes through)", it->second.c_str());
    it = lt.set.info.find("inside_voxels");
    if (it != lt.set.info.end()) std::printf(", %s inside", it->second.c_str());
    std::printf("\n");
    for (const auto& kv : lt.set.info)
      if (kv.first != "shell_voxels" && kv.first != "inside_voxels")
        std::printf("  %-22s %s\n", kv.first.c_str(), kv.second.c_str());
    std::printf("time     %.3f s read + voxelise, %.3f s total\n", read_s, total_s);
    std::printf("wrote    %s\n", o.output.c_str());
  }
  return 0;
}

}  // namespace graspmap::app
