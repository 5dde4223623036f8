// The map as map.html carries it: one binary block (base64 in the page)
// holding typed arrays, and the JSON that names them. Sized by what the page
// shows: a voxel costs its position (a varint of the step from the previous
// voxel's linear key over the map's box, one or two bytes along a surface
// scan), its normal (3 x int8, for shading) and one bit; the scores, best
// roll and per-roll scores are written only for the voxels that have a score
// above 0 (the others are 0 under every roll, best roll 0). Every value is
// the view's, rounded to float32 where it is a score. The page's decoder
// (viewer.html, `decodeMap`) reads exactly this layout. With an approach
// corridor, one bit per voxel and roll where it failed; with a candidate
// filter, the voxels it removed: their keys (over the same box), normals and
// the filters' bits.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "exporter_common.hpp"
#include "graspmap/plugin_abi.h"

namespace graspmap::exporters {

struct ViewerBuffers {
  std::string bytes;            // every array, each starting on a 4-byte boundary
  nlohmann::ordered_json index;  // name -> {offset, length, type}, and the box of the positions
};

inline ViewerBuffers viewer_buffers(const gm_run_view* v, const uint8_t* fragile, const double* p_success);
inline std::string base64(const std::string& bytes);

namespace viewer_detail {

class Block {
 public:
  explicit Block(ViewerBuffers* out) : out_(out) {}
  // Appends `n` elements of `type` ("uint8", "int8", "float32") under `name`.
  void add(const char* name, const char* type, const void* data, size_t n, size_t element_bytes) {
    while (out_->bytes.size() % 4) out_->bytes += '\0';
    out_->index[name] = {{"offset", out_->bytes.size()}, {"length", n}, {"type", type}};
    out_->bytes.append(static_cast<const char*>(data), n * element_bytes);
  }

 private:
  ViewerBuffers* out_;
};

inline void put_varint(std::vector<uint8_t>* out, uint64_t u) {
  for (; u >= 128; u >>= 7) out->push_back(uint8_t(u | 128));
  out->push_back(uint8_t(u));
}

inline void set_bit(std::vector<uint8_t>* bits, size_t n) { (*bits)[n >> 3] |= uint8_t(1u << (n & 7)); }

// True when voxel n has a score above 0 under some roll, or a best roll
// other than 0: the voxels whose scores are written.
inline bool scored(const gm_run_view* v, size_t n) {
  if (v->value[n] != 0 || v->best_roll[n] != 0) return true;
  for (size_t q = 0; q < v->rolls; ++q)
    if (v->roll_scores[n * v->rolls + q] != 0) return true;
  return false;
}

// The box of the map's and the filtered voxels, in voxel indices.
struct KeyBox {
  int64_t lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};
  bool empty = true;
  void add(const int32_t* p) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = empty ? p[a] : std::min(lo[a], int64_t(p[a]));
      hi[a] = empty ? p[a] : std::max(hi[a], int64_t(p[a]));
    }
    empty = false;
  }
  int64_t size(int a) const { return hi[a] - lo[a] + 1; }
};

// Voxels in voxel order as zigzag varints of the step between their linear
// keys over the box, and their normals as int8 x 127.
inline void put_voxels(const KeyBox& box, const int32_t* voxels, const double* normals, size_t n,
                       std::vector<uint8_t>* keys, std::vector<int8_t>* out_normals) {
  const int64_t nx = box.size(0), ny = box.size(1);
  keys->reserve(2 * n);
  out_normals->resize(3 * n);
  int64_t previous = 0;
  for (size_t v = 0; v < n; ++v) {
    const int32_t* p = voxels + 3 * v;
    int64_t key = ((p[2] - box.lo[2]) * ny + (p[1] - box.lo[1])) * nx + (p[0] - box.lo[0]), step = key - previous;
    put_varint(keys, step >= 0 ? uint64_t(step) << 1 : (uint64_t(-(step + 1)) << 1) | 1);  // zigzag
    previous = key;
    for (size_t a = 0; a < 3; ++a) {
      double c = std::round(127.0 * normals[3 * v + a]);
      (*out_normals)[3 * v + a] = int8_t(std::max(-127.0, std::min(127.0, std::isfinite(c) ? c : 0.0)));
    }
  }
}

}  // namespace viewer_detail

inline ViewerBuffers viewer_buffers(const gm_run_view* v, const uint8_t* fragile, const double* p_success) {
  using namespace viewer_detail;
  const size_t n_voxels = v->voxel_count, rolls = v->rolls;
  ViewerBuffers out;
  Block block(&out);
  const uint8_t* corridor = voxel_corridor_failed(v);
  const size_t n_filtered = has_filters(v) ? v->filtered_voxel_count : 0;
  KeyBox box;
  for (size_t n = 0; n < n_voxels; ++n) box.add(v->voxels + 3 * n);
  for (size_t f = 0; f < n_filtered; ++f) box.add(v->filtered_voxels + 3 * f);
  const int64_t nx = box.size(0), ny = box.size(1), nz = box.size(2);
  // The page decodes keys as JavaScript numbers: exact below 2^53.
  if (!box.empty && double(nx) * double(ny) * double(nz) >= 9007199254740992.0)
    throw std::runtime_error("the map's box is too large for the viewer; write it without html (--formats)");
  out.index["box"] = {{"lo", {box.lo[0], box.lo[1], box.lo[2]}}, {"size", {nx, ny, nz}}};

  std::vector<uint8_t> keys, scored_bits((n_voxels + 7) / 8), fragile_bits(fragile ? (n_voxels + 7) / 8 : 0),
      best, corridor_bits(corridor ? (n_voxels * rolls + 7) / 8 : 0);
  std::vector<int8_t> normals;
  std::vector<float> value, roll_scores;
  put_voxels(box, v->voxels, v->normals, n_voxels, &keys, &normals);
  for (size_t n = 0; n < n_voxels; ++n) {
    if (fragile && fragile[n]) set_bit(&fragile_bits, n);
    for (size_t q = 0; corridor && q < rolls; ++q)
      if (corridor[n * rolls + q]) set_bit(&corridor_bits, n * rolls + q);
    if (!scored(v, n)) continue;
    set_bit(&scored_bits, n);
    value.push_back(float(v->value[n]));
    best.push_back(v->best_roll[n]);
    for (size_t q = 0; q < rolls; ++q) roll_scores.push_back(float(v->roll_scores[n * rolls + q]));
  }
  block.add("keys", "uint8", keys.data(), keys.size(), 1);
  block.add("normals", "int8", normals.data(), normals.size(), 1);
  block.add("scored", "uint8", scored_bits.data(), scored_bits.size(), 1);
  block.add("value", "float32", value.data(), value.size(), 4);
  block.add("best_roll", "uint8", best.data(), best.size(), 1);
  block.add("roll_scores", "float32", roll_scores.data(), roll_scores.size(), 4);
  if (fragile) block.add("fragile", "uint8", fragile_bits.data(), fragile_bits.size(), 1);
  if (p_success) {
    std::vector<float> p(p_success, p_success + n_voxels);
    block.add("p_success", "float32", p.data(), p.size(), 4);
  }
  if (corridor) block.add("corridor", "uint8", corridor_bits.data(), corridor_bits.size(), 1);
  if (has_filters(v)) {
    std::vector<uint8_t> filtered_keys;
    std::vector<int8_t> filtered_normals;
    put_voxels(box, v->filtered_voxels, v->filtered_normals, n_filtered, &filtered_keys, &filtered_normals);
    block.add("filtered_keys", "uint8", filtered_keys.data(), filtered_keys.size(), 1);
    block.add("filtered_normals", "int8", filtered_normals.data(), filtered_normals.size(), 1);
    block.add("filtered_by", "uint8", v->filtered_by, n_filtered, 1);
  }
  return out;
}

inline std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
  const size_t n = bytes.size();
  std::string s;
  s.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    uint32_t w = uint32_t(p[i]) << 16 | (i + 1 < n ? uint32_t(p[i + 1]) << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
    s += k[w >> 18], s += k[(w >> 12) & 63];
    s += i + 1 < n ? k[(w >> 6) & 63] : '=';
    s += i + 2 < n ? k[w & 63] : '=';
  }
  return s;
}

}  // namespace graspmap::exporters
