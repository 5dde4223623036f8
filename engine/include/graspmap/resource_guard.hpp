// Guards that refuse a run up front, with the estimate, before it allocates
// or writes: the candidates' memory (probe terms and one score per metric)
// and the output files against the free space of the output folder's disk.
// The grid has its own (require_memory in grid.hpp, called by build_grid).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace graspmap {

// Bytes the sweep and the best-grasp selection hold for `candidates`
// (surface voxel x roll pairs) scored by `metrics` metrics.
uint64_t sweep_memory_bytes(uint64_t candidates, size_t metrics);

// Bytes one metric's outputs take (map.ply, map.ot, grasps.json) for a map
// of `map_voxels` voxels with `rolls` rolls and `top` best grasps; a little
// above what the writers produce.
uint64_t output_bytes_estimate(uint64_t map_voxels, uint32_t rolls, uint32_t top);

// Free bytes for an unprivileged writer on the disk holding `folder`, or on
// that of its nearest existing parent (the folder may not exist yet).
// UINT64_MAX when statvfs cannot tell.
uint64_t free_disk_bytes(const std::string& folder);

// The refusal text when `need` bytes do not fit in `free_bytes`, else "":
// the estimate, the free bytes and the folder.
std::string disk_space_error(uint64_t need, uint64_t free_bytes, const std::string& folder);

// The outputs do not fit the output folder's disk; what() is
// disk_space_error's text, to which a caller adds what its user can change.
struct DiskSpaceShort : std::runtime_error {
  DiskSpaceShort(uint64_t need, uint64_t free_bytes, std::string folder);
  uint64_t need, free_bytes;
  std::string folder;
};

// Throws std::runtime_error (one line, with the estimates) when the sweep's
// memory exceeds the memory available (require_memory), DiskSpaceShort when
// `metrics` sets of outputs exceed the free space of `out_dir`'s disk.
void guard_plan_resources(uint64_t candidates, uint64_t map_voxels, uint32_t rolls, uint32_t top,
                          size_t metrics, const std::string& out_dir);

}  // namespace graspmap
