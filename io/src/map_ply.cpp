#include "graspmap/io/map_ply.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/colormap.hpp"

namespace graspmap::io {

namespace {

// The body is assembled in a buffer of this size, passed on when full.
constexpr size_t kPiece = size_t(1) << 18;

template <class T>
char* put(char* at, T v) {
  static_assert(sizeof(T) <= 8, "scalar");
  std::memcpy(at, &v, sizeof(T));  // x86-64 and aarch64 are little-endian
  return at + sizeof(T);
}

std::string one_line(std::string v) {
  for (char& c : v)
    if (c == '\n' || c == '\r') c = ' ';
  return v;
}

std::string header(const MapPlyView& d) {
  std::string h = "ply\nformat binary_little_endian 1.0\n";
  for (const auto& kv : d.comments) h += "comment graspmap " + kv.first + "=" + one_line(kv.second) + "\n";
  for (size_t l = 0; l < d.label_names.size(); ++l)
    h += "comment graspmap material_" + std::to_string(l) + "=" + one_line(d.label_names[l]) + "\n";
  h += "element vertex " + std::to_string(d.count + d.filtered_count) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  h += "property double nx\nproperty double ny\nproperty double nz\n";
  h += "property double score\nproperty uchar best_roll\n";
  for (uint32_t k = 0; k < d.rolls; ++k) h += "property double score_r" + std::to_string(k) + "\n";
  h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (!d.label_names.empty()) h += "property ushort material\n";
  if (d.fragile) h += "property uchar fragile\n";
  if (d.p_success) h += "property double p_success\n";
  if (d.best_depth) h += "property double best_depth\n";
  for (uint32_t k = 0; d.corridor_failed && k < d.rolls; ++k) h += "property uchar corridor_r" + std::to_string(k) + "\n";
  if (d.has_filters) h += "property uchar filtered\n";
  h += "end_header\n";
  return h;
}

}  // namespace

MapPlyView view_of(const MapPlyData& d) {
  const size_t n = d.voxels.size();
  if (d.normals.size() != n || d.value.size() != n || d.best_roll.size() != n ||
      d.roll_scores.size() != n * d.rolls)
    throw std::logic_error("map.ply: inconsistent array sizes");
  const bool labelled = !d.label_names.empty();
  if (labelled && (d.label.size() != n || d.label_names.size() > 65535))
    throw std::logic_error("map.ply: inconsistent labels");
  if (!d.fragile.empty() && d.fragile.size() != n) throw std::logic_error("map.ply: inconsistent fragile flags");
  if (!d.p_success.empty() && d.p_success.size() != n) throw std::logic_error("map.ply: inconsistent p_success");
  if (!d.best_depth.empty() && d.best_depth.size() != n) throw std::logic_error("map.ply: inconsistent best_depth");
  if (!d.corridor_failed.empty() && d.corridor_failed.size() != n * d.rolls)
    throw std::logic_error("map.ply: inconsistent corridor flags");
  const size_t n_filtered = d.filtered_voxels.size();
  if (d.filtered_normals.size() != n_filtered || d.filtered_by.size() != n_filtered)
    throw std::logic_error("map.ply: inconsistent filtered voxels");
  MapPlyView v;
  v.leaf = d.leaf;
  v.rolls = d.rolls;
  v.count = n;
  v.voxels = voxel_triples(d.voxels);
  v.normals = normal_triples(d.normals);
  v.value = d.value.data();
  v.best_roll = d.best_roll.data();
  v.roll_scores = d.roll_scores.data();
  v.comments = d.comments;
  v.label_names = d.label_names;
  if (labelled) v.label = d.label.data();
  if (!d.fragile.empty()) v.fragile = d.fragile.data();
  if (!d.p_success.empty()) v.p_success = d.p_success.data();
  if (!d.best_depth.empty()) v.best_depth = d.best_depth.data();
  if (!d.corridor_failed.empty()) v.corridor_failed = d.corridor_failed.data();
  v.has_filters = d.has_filters || n_filtered;
  v.filtered_count = n_filtered;
  v.filtered_voxels = voxel_triples(d.filtered_voxels);
  v.filtered_normals = normal_triples(d.filtered_normals);
  v.filtered_by = d.filtered_by.data();
  return v;
}

void write_map_ply(const MapPlyView& d, const std::function<void(const char*, size_t)>& put_piece) {
  if (d.label_names.size() > 65535) throw std::logic_error("map.ply: inconsistent labels");
  const std::string h = header(d);
  put_piece(h.data(), h.size());
  const bool labelled = !d.label_names.empty();
  const size_t vertex = 12 + 24 + 8 + 1 + 8 * size_t(d.rolls) + 3 + (labelled ? 2 : 0) + (d.fragile ? 1 : 0) +
                        (d.p_success ? 8 : 0) + (d.best_depth ? 8 : 0) + (d.corridor_failed ? d.rolls : 0) +
                        (d.has_filters ? 1 : 0);
  std::string piece(std::max(kPiece, vertex), '\0');
  char* const begin = piece.data();
  char* const end = begin + piece.size();
  char* at = begin;
  auto room = [&] {
    if (size_t(end - at) < vertex) put_piece(begin, size_t(at - begin)), at = begin;
  };
  const double none = std::numeric_limits<double>::quiet_NaN();
  auto index_of = [](const int32_t* x) { return Index3{x[0], x[1], x[2]}; };
  // A filtered voxel: its place and normal, every score NaN and every flag
  // kNotEvaluated (never computed).
  auto put_filtered = [&](size_t f) {
    room();
    Vec3 c = voxel_centre(index_of(d.filtered_voxels + 3 * f), d.leaf);
    at = put(at, float(c.x)), at = put(at, float(c.y)), at = put(at, float(c.z));
    const double* n = d.filtered_normals + 3 * f;
    at = put(at, n[0]), at = put(at, n[1]), at = put(at, n[2]);
    at = put(at, none);
    at = put(at, uint8_t(0));
    for (uint32_t k = 0; k < d.rolls; ++k) at = put(at, none);
    at = put(at, kFragileGrey), at = put(at, kFragileGrey), at = put(at, kFragileGrey);
    if (labelled) at = put(at, uint16_t(65535));
    if (d.fragile) at = put(at, kNotEvaluated);
    if (d.p_success) at = put(at, none);
    if (d.best_depth) at = put(at, none);
    for (uint32_t k = 0; d.corridor_failed && k < d.rolls; ++k) at = put(at, kNotEvaluated);
    at = put(at, d.filtered_by[f]);
  };
  size_t f = 0;
  for (size_t v = 0; v < d.count; ++v) {
    const Index3 voxel = index_of(d.voxels + 3 * v);
    for (; f < d.filtered_count && in_voxel_order(index_of(d.filtered_voxels + 3 * f), voxel); ++f) put_filtered(f);
    room();
    Vec3 c = voxel_centre(voxel, d.leaf);
    at = put(at, float(c.x)), at = put(at, float(c.y)), at = put(at, float(c.z));
    const double* n = d.normals + 3 * v;
    at = put(at, n[0]), at = put(at, n[1]), at = put(at, n[2]);
    at = put(at, d.value[v]);
    at = put(at, d.best_roll[v]);
    for (uint32_t k = 0; k < d.rolls; ++k) at = put(at, d.roll_scores[v * d.rolls + k]);
    const bool grey = d.fragile && d.fragile[v];
    auto rgb = grey ? std::array<uint8_t, 3>{kFragileGrey, kFragileGrey, kFragileGrey} : viridis(d.value[v]);
    at = put(at, rgb[0]), at = put(at, rgb[1]), at = put(at, rgb[2]);
    if (labelled) at = put(at, uint16_t(d.label[v] < d.label_names.size() ? d.label[v] : 65535u));
    if (d.fragile) at = put(at, uint8_t(d.fragile[v]));
    if (d.p_success) at = put(at, d.p_success[v]);
    if (d.best_depth) at = put(at, d.best_depth[v]);
    for (uint32_t k = 0; d.corridor_failed && k < d.rolls; ++k) at = put(at, d.corridor_failed[v * d.rolls + k]);
    if (d.has_filters) at = put(at, uint8_t(0));
  }
  for (; f < d.filtered_count; ++f) put_filtered(f);
  if (at > begin) put_piece(begin, size_t(at - begin));
}

std::string encode_map_ply(const MapPlyData& d) {
  const MapPlyView v = view_of(d);
  std::string out;
  write_map_ply(v, [&out](const char* p, size_t n) { out.append(p, n); });
  return out;
}

void write_map_ply(const std::string& path, const MapPlyData& d) {
  write_file_atomically(path, encode_map_ply(d));
}

}  // namespace graspmap::io
