#include "graspmap/io/binvox.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "graspmap/core/memory_budget.hpp"

namespace graspmap::io {

BinvoxInfo read_binvox(const std::string& name, const std::string& bytes, const gm_voxel_sink& sink) {
  auto bad = [&](const std::string& why) { return std::runtime_error("binvox '" + name + "': " + why); };
  size_t pos = 0;
  auto line = [&]() {
    size_t e = bytes.find('\n', pos);
    if (e == std::string::npos) throw bad("truncated header");
    std::string l = bytes.substr(pos, e - pos);
    pos = e + 1;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    return l;
  };
  if (line().rfind("#binvox", 0) != 0) throw bad("not a binvox file (no '#binvox' first line)");
  BinvoxInfo bi;
  bool have_dim = false, have_scale = false;
  for (;;) {
    std::string l = line();
    if (l == "data") break;
    std::istringstream in(l);
    std::string key;
    in >> key;
    if (key == "dim") {
      int64_t d0, d1, d2;
      if (!(in >> d0 >> d1 >> d2) || d0 < 1 || d1 < 1 || d2 < 1 || d0 > 65536 || d1 > 65536 || d2 > 65536)
        throw bad("bad dim line '" + l + "'");
      bi.dim[0] = d0, bi.dim[2] = d1, bi.dim[1] = d2;  // file order: x, z, y extents
      have_dim = true;
    } else if (key == "translate") {
      if (!(in >> bi.translate[0] >> bi.translate[1] >> bi.translate[2]) || !std::isfinite(bi.translate[0]) ||
          !std::isfinite(bi.translate[1]) || !std::isfinite(bi.translate[2]))
        throw bad("bad translate line '" + l + "'");
    } else if (key == "scale") {
      if (!(in >> bi.scale) || !(bi.scale > 0) || !std::isfinite(bi.scale)) throw bad("bad scale line '" + l + "'");
      have_scale = true;
    } else if (!key.empty()) {
      throw bad("unknown header line '" + l + "'");
    }
  }
  if (!have_dim) throw bad("no dim line");
  if (!have_scale) bi.scale = 1;
  int64_t dmax = std::max(bi.dim[0], std::max(bi.dim[1], bi.dim[2]));
  bi.leaf = bi.scale / double(dmax);
  const uint64_t total = uint64_t(bi.dim[0]) * uint64_t(bi.dim[1]) * uint64_t(bi.dim[2]);
  // A run pair covers at most 255 voxels: a header claiming more voxels than
  // its data can hold is refused before the grid is allocated.
  const uint64_t most = uint64_t(bytes.size() - pos) / 2 * 255u;
  if (total > most)
    throw bad("the header's dim claims " + std::to_string(total) + " voxels but its " +
              std::to_string(bytes.size() - pos) + " data bytes can hold at most " + std::to_string(most) +
              "; the file is truncated or its header is wrong");
  require_memory(total, "binvox '" + name + "' (" + std::to_string(total) + " voxels decoded)");
  std::vector<uint8_t> v(total, 0);
  uint64_t at = 0;
  while (at < total) {
    if (pos + 2 > bytes.size()) throw bad("data ends after " + std::to_string(at) + " of " + std::to_string(total) + " voxels");
    uint8_t value = uint8_t(bytes[pos]), count = uint8_t(bytes[pos + 1]);
    pos += 2;
    if (value > 1) throw bad("data value " + std::to_string(value) + " is not 0 or 1");
    if (count == 0) throw bad("zero run length in the data");
    if (at + count > total) throw bad("data runs past the " + std::to_string(total) + " voxels of the grid");
    if (value) std::fill(v.begin() + int64_t(at), v.begin() + int64_t(at + count), uint8_t(1)), bi.occupied += count;
    at += count;
  }
  if (sink.set_resolution(sink.host, bi.leaf) != GM_OK) throw bad("the host refused the leaf size");
  // Cell offsets: centre of voxel 0 along each axis, in spec cells.
  int64_t off[3];
  for (int a = 0; a < 3; ++a) {
    const double cell = std::floor((bi.translate[a] + 0.5 * bi.leaf) / bi.leaf);
    if (!(cell >= -32768.0 && cell <= 32767.0)) throw bad("voxels fall outside the OctoMap key range");
    off[a] = int64_t(cell);  // in range: the conversion is exact
    if (off[a] < -32768 || off[a] + bi.dim[a] - 1 > 32767) throw bad("voxels fall outside the OctoMap key range");
  }
  const int64_t D1 = bi.dim[2], D2 = bi.dim[1];  // file's second and third extents (z, y)
  auto occ = [&](int64_t x, int64_t y, int64_t z) { return v[size_t(x * D1 * D2 + z * D2 + y)] != 0; };
  for (int64_t z = 0; z < bi.dim[2]; ++z)
    for (int64_t y = 0; y < bi.dim[1]; ++y)
      for (int64_t x = 0; x < bi.dim[0];) {
        if (!occ(x, y, z)) {
          ++x;
          continue;
        }
        int64_t e = x + 1;
        while (e < bi.dim[0] && occ(e, y, z)) ++e;
        const int32_t mn[3] = {int32_t(off[0] + x), int32_t(off[1] + y), int32_t(off[2] + z)};
        const uint32_t size[3] = {uint32_t(e - x), 1, 1};
        if (sink.add_box(sink.host, mn, size) != GM_OK) throw bad("the host refused a voxel run");
        x = e;
      }
  if (sink.set_info) {
    sink.set_info(sink.host, "format", "binvox");
    sink.set_info(sink.host, "binvox_dim", (std::to_string(bi.dim[0]) + "x" + std::to_string(bi.dim[1]) + "x" +
                                            std::to_string(bi.dim[2])).c_str());
  }
  return bi;
}

}  // namespace graspmap::io
