#include "graspmap/io/map_ply.hpp"

#include <array>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <tuple>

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

// The spec's voxel order: ascending k, j, i.
bool before(const Index3& a, const Index3& b) { return std::tie(a.k, a.j, a.i) < std::tie(b.k, b.j, b.i); }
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
  const bool corridor = !d.corridor_failed.empty();
  if (corridor && d.corridor_failed.size() != n * d.rolls)
    throw std::logic_error("map.ply: inconsistent corridor flags");
  const size_t n_filtered = d.filtered_voxels.size();
  const bool filters = d.has_filters || n_filtered;
  if (d.filtered_normals.size() != n_filtered || d.filtered_by.size() != n_filtered)
    throw std::logic_error("map.ply: inconsistent filtered voxels");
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
  h += "element vertex " + std::to_string(n + n_filtered) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  h += "property double nx\nproperty double ny\nproperty double nz\n";
  h += "property double score\nproperty uchar best_roll\n";
  for (uint32_t k = 0; k < d.rolls; ++k) h += "property double score_r" + std::to_string(k) + "\n";
  h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (labelled) h += "property ushort material\n";
  if (fragile) h += "property uchar fragile\n";
  if (calibrated) h += "property double p_success\n";
  if (depths) h += "property double best_depth\n";
  for (uint32_t k = 0; corridor && k < d.rolls; ++k) h += "property uchar corridor_r" + std::to_string(k) + "\n";
  if (filters) h += "property uchar filtered\n";
  h += "end_header\n";
  std::string out = h;
  out.reserve(h.size() + n * (12 + 24 + 8 + 1 + 8 * d.rolls + 3));
  const double none = std::numeric_limits<double>::quiet_NaN();
  // A filtered voxel: its place and normal, every score NaN (never computed).
  auto put_filtered = [&](size_t f) {
    Vec3 c = voxel_centre(d.filtered_voxels[f], d.leaf);
    put(out, float(c.x)), put(out, float(c.y)), put(out, float(c.z));
    put(out, d.filtered_normals[f].x), put(out, d.filtered_normals[f].y), put(out, d.filtered_normals[f].z);
    put(out, none);
    put(out, uint8_t(0));
    for (uint32_t k = 0; k < d.rolls; ++k) put(out, none);
    put(out, kFragileGrey), put(out, kFragileGrey), put(out, kFragileGrey);
    if (labelled) put(out, uint16_t(65535));
    if (fragile) put(out, uint8_t(0));
    if (calibrated) put(out, none);
    if (depths) put(out, none);
    for (uint32_t k = 0; corridor && k < d.rolls; ++k) put(out, uint8_t(0));
    put(out, d.filtered_by[f]);
  };
  size_t f = 0;
  for (size_t v = 0; v < n; ++v) {
    for (; f < n_filtered && before(d.filtered_voxels[f], d.voxels[v]); ++f) put_filtered(f);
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
    for (uint32_t k = 0; corridor && k < d.rolls; ++k) put(out, d.corridor_failed[v * d.rolls + k]);
    if (filters) put(out, uint8_t(0));
  }
  for (; f < n_filtered; ++f) put_filtered(f);
  return out;
}

void write_map_ply(const std::string& path, const MapPlyData& d) {
  write_file_atomically(path, encode_map_ply(d));
}

}  // namespace graspmap::io
