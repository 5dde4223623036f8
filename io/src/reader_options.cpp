#include "graspmap/io/reader_options.hpp"

#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace graspmap::io {

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

double units_factor(const std::string& n) {
  if (n == "m") return 1;
  if (n == "cm") return 0.01;
  if (n == "mm") return 0.001;
  if (n == "um") return 1e-6;
  if (n == "km") return 1000;
  if (n == "in") return 0.0254;
  if (n == "ft") return 0.3048;
  throw std::invalid_argument("units='" + n + "' is not a known unit: use m, cm, mm, um, km, in or ft");
}

double parse_number(const std::string& key, const std::string& v) {
  char* end = nullptr;
  errno = 0;
  double x = v.empty() ? NAN : std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(x) ||
      v.find_first_of("xXnNiI") != std::string::npos)
    throw std::invalid_argument("option " + key + "='" + v + "' is not a finite decimal number");
  return x;
}

std::vector<double> parse_numbers(const std::string& key, const std::string& value) {
  std::vector<double> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(parse_number(key, cur));
    cur.clear();
  };
  for (char c : value) {
    if (c == ',' || c == ' ' || c == '\t') flush();
    else cur += c;
  }
  flush();
  return out;
}

bool take_geometry_option(GeometryOptions& o, const std::string& key, const std::string& value,
                          const std::string& reader) {
  if (key == "leaf") {
    double h = parse_number(key, value);
    if (!(h > 0)) throw std::invalid_argument(reader + " reader: leaf=" + value + " must be > 0 (metres)");
    o.leaf = h;
  } else if (key == "voxels") {
    double n = parse_number(key, value);
    if (!(n >= 1 && n <= 65536 && n == std::floor(n)))
      throw std::invalid_argument(reader + " reader: voxels=" + value + " must be a whole number from 1 to 65536");
    o.voxels = uint32_t(n);
  } else if (key == "units") {
    o.units = units_factor(value);
    o.units_name = value;
  } else if (key == "scale") {
    double s = parse_number(key, value);
    if (!(s > 0)) throw std::invalid_argument(reader + " reader: scale=" + value + " must be > 0");
    o.scale = s;
  } else if (key == "transform") {
    std::vector<double> t = parse_numbers(key, value);
    if (t.size() == 3) {
      o.transform = {1, 0, 0, t[0], 0, 1, 0, t[1], 0, 0, 1, t[2]};
    } else if (t.size() == 12 || t.size() == 16) {
      if (t.size() == 16 && !(t[12] == 0 && t[13] == 0 && t[14] == 0 && t[15] == 1))
        throw std::invalid_argument(reader + " reader: transform's last row must be 0 0 0 1 (an affine map)");
      for (int i = 0; i < 12; ++i) o.transform[i] = t[i];
    } else {
      throw std::invalid_argument(reader + " reader: transform='" + value +
                                  "' needs 3 numbers (a translation), or 12 or 16 (a row-major 3x4 or 4x4 matrix)");
    }
    const auto& m = o.transform;
    double det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
                 m[2] * (m[4] * m[9] - m[5] * m[8]);
    if (!(std::fabs(det) > 1e-12))
      throw std::invalid_argument(reader + " reader: transform is singular (determinant " + num(det) + ")");
    o.has_transform = true;
  } else {
    return false;
  }
  return true;
}

double resolve_leaf(const GeometryOptions& o, Vec3 lo, Vec3 hi, const std::string& reader) {
  double h = o.leaf;
  if (std::isnan(h)) {
    if (o.voxels == 0)
      throw std::invalid_argument(reader + " reader: needs a leaf size: give leaf=METRES (--leaf) or voxels=N (--voxels)");
    double longest = std::max(hi.x - lo.x, std::max(hi.y - lo.y, hi.z - lo.z));
    if (!(longest > 0))
      throw std::invalid_argument(reader + " reader: voxels=N needs an extent, but the input is flat in every axis; give leaf=METRES");
    h = longest / o.voxels;
  }
  return h;
}

void check_index_range(Vec3 lo, Vec3 hi, double h, const std::string& what) {
  for (int a = 0; a < 3; ++a) {
    double l = std::floor(lo[a] / h), u = std::floor(hi[a] / h);
    if (!(l >= -32768 && u <= 32767))
      throw std::runtime_error(what + ": at leaf " + num(h) + " m the extent " + num(lo[a]) + " .. " + num(hi[a]) +
                               " m spans voxel indices " + num(l) + " .. " + num(u) +
                               ", outside the OctoMap key range -32768 .. 32767; use a coarser leaf");
  }
}

}  // namespace graspmap::io
