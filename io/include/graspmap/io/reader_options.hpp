// Reader options shared by the readers that voxelise continuous geometry
// (mesh, cloud): the leaf size or a voxel count, units, scale and a rigid or
// affine transform. Values arrive as "key=value" strings (plugin_abi.h
// gm_option); every parse error names the key and the accepted form.
//
// Order of operations on a point p (file units): q = T * (units * scale * p),
// T the 3x4 (or 4x4 with last row 0 0 0 1) row-major transform. The leaf is in
// metres, after the transform.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap::io {

struct GeometryOptions {
  double leaf = NAN;        // leaf=METRES
  uint32_t voxels = 0;      // voxels=N: the longest side spans N voxels
  double units = 1;         // units=m|cm|mm|um|km|in|ft (factor to metres)
  std::string units_name = "m";
  double scale = 1;         // scale=S (after units)
  bool has_transform = false;
  std::array<double, 12> transform{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};  // row-major 3x4
};

// Metres per unit, or throws listing the accepted names.
double units_factor(const std::string& name);

// A finite decimal number (throws naming `key`).
double parse_number(const std::string& key, const std::string& value);
// A comma- or space-separated list of finite numbers (throws naming `key`).
std::vector<double> parse_numbers(const std::string& key, const std::string& value);

// Consumes the key when it is one of leaf, voxels, units, scale, transform;
// returns false for any other key. Throws on a bad value.
bool take_geometry_option(GeometryOptions& o, const std::string& key, const std::string& value,
                          const std::string& reader);

// units * scale, then the transform.
inline Vec3 apply_geometry(const GeometryOptions& o, Vec3 p) {
  double s = o.units * o.scale;
  Vec3 q{p.x * s, p.y * s, p.z * s};
  if (!o.has_transform) return q;
  const auto& t = o.transform;
  return {t[0] * q.x + t[1] * q.y + t[2] * q.z + t[3], t[4] * q.x + t[5] * q.y + t[6] * q.z + t[7],
          t[8] * q.x + t[9] * q.y + t[10] * q.z + t[11]};
}

// The leaf: leaf= when given, else longest side / voxels; throws naming the
// reader when neither was given or the result is not a usable size.
double resolve_leaf(const GeometryOptions& o, Vec3 lo, Vec3 hi, const std::string& reader);

// Checks that the bounding box at this leaf stays inside the 32-bit index
// range and the OctoMap key range (+-32768 voxels), throwing with the numbers.
void check_index_range(Vec3 lo, Vec3 hi, double leaf, const std::string& what);

// Text of a few numbers for messages.
std::string num(double v);

}  // namespace graspmap::io
