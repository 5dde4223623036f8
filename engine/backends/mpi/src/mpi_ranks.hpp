// The ranks' MPI side, in the module graspmap_mpi.so (ranks_mpi.cpp): what
// ranks.cpp calls once MPI runs. ranks.cpp opens the module only for
// --backend mpi under a launcher, so no other run maps Open MPI, hwloc and
// libevent. An internal interface within one build (graspmap/build_module.hpp):
// C++ types cross it, and the build id covers this header and sweep.hpp.
#pragma once

#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/backends/mpi/ranks.hpp"
#include "graspmap/sweep.hpp"

namespace graspmap::ranks_internal {

// Each entry is the ranks.hpp function of the same name while MPI runs
// (after start, before stop).
struct MpiRanks {
  void (*start)();  // MPI_Init_thread, this rank and the size
  void (*stop)();   // the ranks wait for each other asleep, then MPI_Finalize
  bool (*active)();
  int (*rank)();
  int (*size)();
  PhaseOutcome (*on_all_ranks)(const std::function<void()>& phase,
                               const std::function<std::string(const std::exception&)>& error_line);
  void (*gather_blocks)(SweepResult& r, const std::vector<uint32_t>& voxels);
  void (*gather_block_bytes)(const void* mine, void* all, uint64_t n, size_t item_bytes);
  int (*sum_on_root)(int value);
  double (*max_on_root)(double value);
  std::string (*summary)();
};

}  // namespace graspmap::ranks_internal

extern "C" {
// The module's table (the entry ranks.cpp looks up).
__attribute__((visibility("default"))) const graspmap::ranks_internal::MpiRanks* graspmap_mpi_ranks(void);
}
