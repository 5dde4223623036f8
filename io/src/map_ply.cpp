#include "graspmap/io/map_ply.hpp"

#include <array>
#include <cstring>
#include <stdexcept>

#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/colormap.hpp"

namespace graspmap::io {

namespace {
template <class T>
void put(std::string& out, T v) {
  static_assert(sizeof(T) <= 8, "scalar");
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // x86-64 and aarch64 are little-endian
  out.append(b, sizeof(T));
}
}  // namespace

std::string encode_map_ply(const MapPlyData& d) {
  const size_t n = d.voxels.size();
  if (d.normals.size() != n || d.value.size() != n || d.best_roll.size() != n ||
      d.roll_scores.size() != n * d.rolls)
    throw std::logic_error("map.ply: inconsistent array sizes");
  const bool labelled = !d.label_names.empty();
  if (labelled && (d.label.size() != n || d.label_names.size() > 65535))
    throw std::logic_error("map.ply: inconsistent labels");
  const bool fragile = !d.fragile.empty();
  if (fragile && d.fragile.size() != n) throw std::logic_error("map.ply: inconsistent fragile flags");
  const bool calibrated = !d.p_success.empty();
  if (calibrated && d.p_success.size() != n) throw std::logic_error("map.ply: inconsistent p_success");
  const bool depths = !d.best_depth.empty();
  if (depths && d.best_depth.size() != n) throw std::logic_error("map.ply: inconsistent best_depth");
  std::string h = "ply\nformat binary_little_endian 1.0\n";
  for (const auto& kv : d.comments) {
    std::string k = kv.first, v = kv.second;
    for (char& c : v)
      if (c == '\n' || c == '\r') c = ' ';
    h += "comment graspmap " + k + "=" + v + "\n";
  }
  for (size_t l = 0; labelled && l < d.label_names.size(); ++l) {
    std::string v = d.label_names[l];
    for (char& c : v)
      if (c == '\n' || c == '\r') c = ' ';
    h += "comment graspmap material_" + std::to_string(l) + "=" + v + "\n";
  }
  h += "element vertex " + std::to_string(n) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  h += "property double nx\nproperty double ny\nproperty double nz\n";
  h += "property double score\nproperty uchar best_roll\n";
  for (uint32_t k = 0; k < d.rolls; ++k) h += "property double score_r" + std::to_string(k) + "\n";
  h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (labelled) h += "property ushort material\n";
  if (fragile) h += "property uchar fragile\n";
  if (calibrated) h += "property double p_success\n";
  if (depths) h += "property double best_depth\n";
  h += "end_header\n";
  std::string out = h;
  out.reserve(h.size() + n * (12 + 24 + 8 + 1 + 8 * d.rolls + 3));
  for (size_t v = 0; v < n; ++v) {
    Vec3 c = voxel_centre(d.voxels[v], d.leaf);
    put(out, float(c.x)), put(out, float(c.y)), put(out, float(c.z));
    put(out, d.normals[v].x), put(out, d.normals[v].y), put(out, d.normals[v].z);
    put(out, d.value[v]);
    put(out, d.best_roll[v]);
    for (uint32_t k = 0; k < d.rolls; ++k) put(out, d.roll_scores[v * d.rolls + k]);
    const bool grey = fragile && d.fragile[v];
    auto rgb = grey ? std::array<uint8_t, 3>{kFragileGrey, kFragileGrey, kFragileGrey} : viridis(d.value[v]);
    put(out, rgb[0]), put(out, rgb[1]), put(out, rgb[2]);
    if (labelled) put(out, uint16_t(d.label[v] < d.label_names.size() ? d.label[v] : 65535u));
    if (fragile) put(out, uint8_t(d.fragile[v]));
    if (calibrated) put(out, d.p_success[v]);
    if (depths) put(out, d.best_depth[v]);
  }
  return out;
}

void write_map_ply(const std::string& path, const MapPlyData& d) {
  write_file_atomically(path, encode_map_ply(d));
}

}  // namespace graspmap::io
