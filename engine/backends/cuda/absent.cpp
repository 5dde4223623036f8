// Built instead of cuda_device.cu when CMake found no nvcc: --backend cuda
// then says so in one line (the emulated device still works).
#include <stdexcept>

#include "backends/cuda/sweep_device.hpp"

namespace graspmap {

bool cuda_built() { return false; }

std::unique_ptr<SweepDevice> open_cuda_device() {
  throw std::runtime_error(
      "--backend cuda: this graspmap was built without CUDA (CMake found no nvcc); "
      "install the CUDA toolkit and rebuild, or use --backend cpu");
}

}  // namespace graspmap
