// map.ply read back (io::read_map_ply, what `route` and `update` read):
// whatever the bytes, it refuses with std::runtime_error or returns a map
// whose arrays agree in size, with leaf > 0, rolls in 1..255, every best roll
// below rolls and every filter value a known bit set; encoding that map and
// reading it again gives the same arrays.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "graspmap/io/map_ply.hpp"

using namespace graspmap;

namespace {

void check_shape(const io::MapPlyData& d, const char* what) {
  const size_t n = d.voxels.size(), f = d.filtered_voxels.size();
  if (!(d.leaf > 0) || !std::isfinite(d.leaf) || d.rolls < 1 || d.rolls > 255)
    fuzz::broken(std::string(what) + ": leaf or rolls out of range");
  if (d.normals.size() != n || d.value.size() != n || d.best_roll.size() != n || d.roll_scores.size() != n * d.rolls)
    fuzz::broken(std::string(what) + ": the per-voxel arrays disagree in size");
  if (!d.corridor_failed.empty() && d.corridor_failed.size() != n * d.rolls)
    fuzz::broken(std::string(what) + ": corridor flags of another size");
  if (d.filtered_normals.size() != f || d.filtered_by.size() != f)
    fuzz::broken(std::string(what) + ": the filtered arrays disagree in size");
  for (uint8_t b : d.best_roll)
    if (b >= d.rolls) fuzz::broken(std::string(what) + ": a best roll beyond the rolls");
  for (uint8_t b : d.filtered_by)
    if (b == 0 || b > (io::kFilteredByCone | io::kFilteredByReach))
      fuzz::broken(std::string(what) + ": a filter value");
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static fuzz::ScratchFile file(".ply");
  const std::string& path = file.write(std::string(reinterpret_cast<const char*>(data), size));
  io::MapPlyData d;
  try {
    d = io::read_map_ply(path);
  } catch (const std::runtime_error&) {
    return 0;
  }
  check_shape(d, "read_map_ply");
  // The lattice positions come back only where a float holds the centre
  // exactly; the rest of the map must come back bit for bit.
  io::MapPlyData again;
  try {
    again = io::read_map_ply(file.write(io::encode_map_ply(d)));
  } catch (const std::exception& e) {
    fuzz::broken(std::string("a map read back does not read again once encoded: ") + e.what());
  }
  check_shape(again, "read_map_ply of encode_map_ply");
  if (again.voxels.size() != d.voxels.size() || again.filtered_voxels.size() != d.filtered_voxels.size() ||
      !same_bits(again.value, d.value) || !same_bits(again.roll_scores, d.roll_scores) ||
      !same_bits(again.best_roll, d.best_roll) || !same_bits(again.corridor_failed, d.corridor_failed) ||
      !same_bits(again.filtered_by, d.filtered_by) || again.has_filters != d.has_filters ||
      again.comments != d.comments)
    fuzz::broken("encode_map_ply then read_map_ply changed the map");
  return 0;
}
