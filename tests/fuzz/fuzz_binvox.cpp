// binvox files (io::read_binvox, the binvox reader's parser). Whatever the
// bytes: a refusal (std::exception) or runs whose voxels add up to the
// occupied count it reports, at a finite leaf > 0, inside the key range.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "graspmap/io/binvox.hpp"

using namespace graspmap;

namespace {

struct Count {
  double leaf = 0;
  uint64_t voxels = 0;
};

int set_resolution(void* host, double leaf) {
  static_cast<Count*>(host)->leaf = leaf;
  return GM_OK;
}

int add_box(void* host, const int32_t min[3], const uint32_t size[3]) {
  for (int a = 0; a < 3; ++a)
    if (size[a] == 0 || int64_t(min[a]) < -32768 || int64_t(min[a]) + size[a] - 1 > 32767)
      fuzz::broken("a run outside the OctoMap key range or empty");
  static_cast<Count*>(host)->voxels += uint64_t(size[0]) * size[1] * size[2];
  return GM_OK;
}

void set_info(void*, const char*, const char*) {}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  Count c;
  gm_voxel_sink sink{&c, set_resolution, add_box, set_info, nullptr};
  io::BinvoxInfo info;
  try {
    info = io::read_binvox("fuzz.binvox", bytes, sink);
  } catch (const std::exception&) {
    return 0;
  }
  if (!(c.leaf > 0) || !std::isfinite(c.leaf)) fuzz::broken("an accepted binvox has no finite leaf > 0");
  if (c.voxels != info.occupied) fuzz::broken("the runs sent do not add up to the occupied count");
  return 0;
}
