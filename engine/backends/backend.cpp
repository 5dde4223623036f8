#include "backends/backend.hpp"

namespace graspmap {

const SweepBackend& sweep_backend(Backend b) {
  switch (b) {
    case Backend::Reference:
      return reference_backend();
    case Backend::Cuda:
      return cuda_backend();
    case Backend::Cpu:
      break;
  }
  return cpu_backend();
}

const char* backend_name(Backend b) { return sweep_backend(b).name(); }

SweepResult run_sweep(const Grid& g, const Surface& s, const ProbeSetup& setup,
                      const std::vector<SelectedMetric>& metrics, const std::vector<uint32_t>& voxels,
                      const SweepOptions& opt) {
  if (!opt.depths.empty()) return run_depth_sweep(g, s, setup, metrics, voxels, opt);
  const SweepInput in{g, s, setup, metrics, voxels, opt, std::chrono::steady_clock::now()};
  SweepResult r = sized_sweep_result(voxels, metrics.size(), opt);
  size_metric_terms(r, metrics);
  sweep_backend(opt.backend).sweep(in, r);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - in.start).count();
  return r;
}

}  // namespace graspmap
