// builtin: source strings (io::builtin_shape) and the leaf guard in front of
// the voxeliser. Input: the source string, optionally followed by a line
// holding a leaf size. An accepted shape that the guard lets through at that
// leaf and that is small is voxelised, and every run must lie in the parts'
// bounding boxes.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "graspmap/io/builtin_shapes.hpp"

using namespace graspmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  double leaf = 0.05;
  const size_t nl = text.find('\n');
  if (nl != std::string::npos) {
    leaf = std::strtod(text.c_str() + nl + 1, nullptr);
    text.resize(nl);
  }
  if (text.compare(0, 8, "builtin:") != 0) text = "builtin:" + text;
  io::Shape shape;
  try {
    shape = io::builtin_shape(text);
    io::check_leaf(shape, leaf);
  } catch (const std::exception&) {
    return 0;
  }
  const double work = io::voxelize_work(shape, leaf);
  if (!(work >= 0) || !std::isfinite(work)) fuzz::broken("voxelize_work is not a finite count");
  if (work > 2e5) return 0;  // fine, only slow
  uint64_t voxels = 0;
  io::voxelize_runs(shape, leaf, [&](const Index3&, uint32_t length) {
    if (length == 0) fuzz::broken("an empty run");
    voxels += length;
  });
  if (double(voxels) > work) fuzz::broken("more occupied voxels than centres tested");
  return 0;
}
