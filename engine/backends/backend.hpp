// The backends of the sweep, one folder each: cpu/ (the row-span fast path),
// reference/ (every centre looked up in an octree), cuda/ (the same probes as
// kernels, or their host emulation). Each fills the same pre-sized
// SweepResult for a block of swept voxels and all their rolls, so that
// everything after the sweep (map, best grasps, exporters, MPI's gather) is
// shared. run_sweep (sweep.hpp) picks the backend of SweepOptions::backend.
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "graspmap/sweep.hpp"

namespace graspmap {

// What a backend sweeps: the prepared target's grid and surface, the probe
// set-up, the metrics, and the swept voxels (surface indices, ascending; all
// of a target's, or one rank's block).
struct SweepInput {
  const Grid& grid;
  const Surface& surface;
  const ProbeSetup& setup;
  const std::vector<SelectedMetric>& metrics;
  const std::vector<uint32_t>& voxels;
  const SweepOptions& opt;
  std::chrono::steady_clock::time_point start;  // when run_sweep was called (SweepResult's set-up time)
};

class SweepBackend {
 public:
  virtual ~SweepBackend() = default;
  // The --backend name.
  virtual const char* name() const = 0;
  // False when this graspmap was built without it (cuda without nvcc); the
  // sweep then throws the one line that says so.
  virtual bool built() const { return true; }
  // Fills r, which comes from sized_sweep_result(in.voxels, ...): terms and
  // scores of every candidate, and what the backend reports (set-up time,
  // CPU time, device, notes). run_sweep sets r.seconds.
  virtual void sweep(const SweepInput& in, SweepResult& r) const = 0;
};

// The backend behind `b`.
const SweepBackend& sweep_backend(Backend b);

// Each backend's single object (backends/<name>/).
const SweepBackend& cpu_backend();
const SweepBackend& reference_backend();
const SweepBackend& cuda_backend();

}  // namespace graspmap
