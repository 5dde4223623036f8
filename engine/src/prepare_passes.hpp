// Whether one of the preparation's passes over a grid (the surface, the
// normals' surface mask, the mass moments) runs on the run's threads.
// Private to the engine.
#pragma once

#include <cstdint>

namespace graspmap::prepare_passes {

// Below a few MiB of grid a pass takes about a millisecond on one thread:
// less than what a parallel region's wake-up and barrier cost where the
// cores are shared (a preempted thread holds the barrier for its time slice).
constexpr uint64_t kThreadedGridBytes = uint64_t(4) << 20;

inline bool on_threads(uint64_t grid_bytes) { return grid_bytes >= kThreadedGridBytes; }

}  // namespace graspmap::prepare_passes
