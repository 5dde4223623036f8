// map.ply (outputs.md): binary little-endian PLY, one vertex per scored
// surface voxel in voxel order: float x y z (centre), double nx ny nz (inward
// normal), double score, uchar best_roll, double score_r0..score_r{R-1},
// uchar red green blue (viridis), then ushort material where the target has
// labels, then double p_success where the run was calibrated (plan
// --calibration), then double best_depth where it swept --depths, then uchar
// corridor_r0..corridor_r{R-1} where it checked an approach corridor, then
// uchar filtered where a candidate filter was given. Header comments
// "graspmap key=value".
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap::io {

struct MapPlyData {
  double leaf = 0;
  uint32_t rolls = 0;
  std::vector<Index3> voxels;
  std::vector<Vec3> normals;
  std::vector<double> value;       // per voxel
  std::vector<uint8_t> best_roll;  // per voxel
  std::vector<double> roll_scores; // voxel*rolls + k
  std::vector<std::pair<std::string, std::string>> comments;  // key=value
  // Reader labels (OBJ materials), when the target has them: a trailing
  // `property ushort material` (65535: none) and one header comment
  // "graspmap material_N=NAME" per name. Empty: neither is written.
  std::vector<std::string> label_names;
  std::vector<uint32_t> label;     // per voxel, index into label_names or 0xffffffff
  // In a run with fragile zones: 1 per fragile voxel, written as a trailing
  // `property uchar fragile`, its colour grey (kFragileGrey) rather than the
  // score's. Empty: not written.
  std::vector<uint8_t> fragile;
  // Per voxel, the calibrated success probability of the map value (plan
  // --calibration); empty: the property is not written.
  std::vector<double> p_success;
  // Per voxel, the standoff of the map value's candidate (plan --depths);
  // empty: the property is not written.
  std::vector<double> best_depth;
  // Per voxel and roll (voxel*rolls + k), 1 where the approach corridor held
  // an occupied voxel, so that the score was set to 0 (plan
  // --approach-clearance); empty: the properties are not written.
  std::vector<uint8_t> corridor_failed;
  // The voxels a candidate filter removed (plan --approach-cone, --reach),
  // in voxel order, with their normals and the filters that removed them
  // (kFilteredByCone | kFilteredByReach). They are written as vertices of
  // their own among the scored ones, in voxel order, with `filtered` set
  // and every score NaN and every flag (fragile, corridor_r*)
  // kNotEvaluated (never computed); `filtered` is written (0 on the scored
  // vertices) when filtered_voxels or has_filters is set.
  std::vector<Index3> filtered_voxels;
  std::vector<Vec3> filtered_normals;
  std::vector<uint8_t> filtered_by;
  bool has_filters = false;
};

constexpr uint8_t kFilteredByCone = 1;
constexpr uint8_t kFilteredByReach = 2;

// A filtered vertex's `fragile` and `corridor_r*`: neither was evaluated
// (only the scored candidates are), so neither 0 nor 1.
constexpr uint8_t kNotEvaluated = 255;

// The colour of a fragile voxel in the map and the pictures: a neutral grey,
// outside viridis.
constexpr uint8_t kFragileGrey = 128;

// A map.ply's arrays where they already are (no copy): what the writer
// reads. Per voxel: voxels i j k, normals x y z; an optional array is null
// where the property is not written (label_names empty: no labels).
struct MapPlyView {
  double leaf = 0;
  uint32_t rolls = 0;
  size_t count = 0;
  const int32_t* voxels = nullptr;
  const double* normals = nullptr;
  const double* value = nullptr;
  const uint8_t* best_roll = nullptr;
  const double* roll_scores = nullptr;  // count * rolls
  std::vector<std::pair<std::string, std::string>> comments;
  std::vector<std::string> label_names;
  const uint32_t* label = nullptr;
  const uint8_t* fragile = nullptr;
  const double* p_success = nullptr;
  const double* best_depth = nullptr;
  const uint8_t* corridor_failed = nullptr;  // count * rolls
  // The filtered vertices (MapPlyData's filtered_*), merged in voxel order;
  // has_filters: `filtered` is written.
  bool has_filters = false;
  size_t filtered_count = 0;
  const int32_t* filtered_voxels = nullptr;
  const double* filtered_normals = nullptr;
  const uint8_t* filtered_by = nullptr;
};

// Voxels and normals as the int32 and double triples a view (and the
// exporters' gm_run_view) passes: the same memory, not a copy.
static_assert(sizeof(Index3) == 3 * sizeof(int32_t) && std::is_standard_layout_v<Index3>);
static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>);
inline const int32_t* voxel_triples(const std::vector<Index3>& v) { return reinterpret_cast<const int32_t*>(v.data()); }
inline const double* normal_triples(const std::vector<Vec3>& n) { return reinterpret_cast<const double*>(n.data()); }

// The view of `d`; throws std::logic_error when its arrays' sizes disagree.
MapPlyView view_of(const MapPlyData& d);

// Writes the map.ply of `d` through `put`, header first, in pieces of at
// most a few hundred KiB, so that a large map is never held whole.
void write_map_ply(const MapPlyView& d, const std::function<void(const char*, size_t)>& put);

std::string encode_map_ply(const MapPlyData& d);
void write_map_ply(const std::string& path, const MapPlyData& d);

// A map.ply written by encode_map_ply, read back: voxels (from the centres
// and the `resolution` comment), normals, value, best_roll, roll_scores,
// the corridor flags, the filtered vertices (into filtered_*) and the
// comments; the labels, fragile flags, p_success and best_depth are not read.
// Throws one line naming the file for anything else (another format, a
// missing property or comment, a body of the wrong length).
MapPlyData read_map_ply(const std::string& path);

}  // namespace graspmap::io
