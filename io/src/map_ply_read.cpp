// Reading back the map.ply of encode_map_ply (map_ply.hpp).
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>

#include "graspmap/io/map_ply.hpp"

namespace graspmap::io {

namespace {

struct Property {
  std::string type, name;
  size_t offset = 0;
};

size_t type_size(const std::string& t) {
  if (t == "float") return 4;
  if (t == "double") return 8;
  if (t == "uchar") return 1;
  if (t == "ushort") return 2;
  return 0;
}

template <class T>
T get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // little-endian hosts, as the writer
  return v;
}

}  // namespace

MapPlyData read_map_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto bad = [&](const std::string& why) {
    return std::runtime_error("'" + path + "' is not a graspmap map.ply: " + why + "; give the map.ply of a plan");
  };
  const size_t end = bytes.find("end_header\n");
  if (bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0) != 0 || end == std::string::npos)
    throw bad("no binary little-endian PLY header");
  std::istringstream header(bytes.substr(0, end));
  MapPlyData d;
  std::map<std::string, std::string> comment;
  std::vector<Property> props;
  uint64_t count = 0;
  size_t stride = 0;
  bool vertex = false;
  for (std::string line; std::getline(header, line);) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "comment" && line.rfind("comment graspmap ", 0) == 0) {
      const std::string kv = line.substr(17);
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) continue;
      // As the writer keeps them: no line break inside a value.
      std::string value = kv.substr(eq + 1);
      for (char& c : value)
        if (c == '\r') c = ' ';
      comment[kv.substr(0, eq)] = value;
      d.comments.push_back({kv.substr(0, eq), value});
    } else if (w == "element") {
      std::string name;
      if (!(ls >> name >> count) || name != "vertex" || vertex) throw bad("one element, vertex, expected");
      vertex = true;
    } else if (w == "property") {
      Property p;
      ls >> p.type >> p.name;
      if (!type_size(p.type)) throw bad("property type '" + p.type + "'");
      p.offset = stride;
      stride += type_size(p.type);
      props.push_back(p);
    }
  }
  auto number = [&](const char* key) {
    const auto it = comment.find(key);
    if (it == comment.end()) throw bad(std::string("no '") + key + "' comment");
    char* e = nullptr;
    const double v = std::strtod(it->second.c_str(), &e);
    if (e == it->second.c_str() || *e || !std::isfinite(v)) throw bad(std::string("comment '") + key + "' is no number");
    return v;
  };
  d.leaf = number("resolution");
  const double rolls = number("rolls");
  if (!(d.leaf > 0) || !(rolls >= 1 && rolls <= 255 && rolls == std::floor(rolls))) throw bad("resolution or rolls out of range");
  d.rolls = uint32_t(rolls);
  auto column = [&](const std::string& name, const std::string& type) {
    for (const Property& p : props)
      if (p.name == name) {
        if (p.type != type) throw bad("property '" + name + "' is not " + type);
        return p.offset;
      }
    throw bad("no property '" + name + "'");
  };
  auto has = [&](const std::string& name) {
    for (const Property& p : props)
      if (p.name == name) return true;
    return false;
  };
  const size_t ox = column("x", "float"), oy = column("y", "float"), oz = column("z", "float");
  const size_t onx = column("nx", "double"), ony = column("ny", "double"), onz = column("nz", "double");
  const size_t os = column("score", "double"), ob = column("best_roll", "uchar");
  std::vector<size_t> orolls;
  for (uint32_t k = 0; k < d.rolls; ++k) orolls.push_back(column("score_r" + std::to_string(k), "double"));
  // The approach corridor's flags, every roll's or none.
  std::vector<size_t> ocorridor;
  if (has("corridor_r0"))
    for (uint32_t k = 0; k < d.rolls; ++k) ocorridor.push_back(column("corridor_r" + std::to_string(k), "uchar"));
  d.has_filters = has("filtered");
  const size_t ofiltered = d.has_filters ? column("filtered", "uchar") : 0;
  const size_t body = end + std::strlen("end_header\n");
  if (stride == 0 || (bytes.size() - body) / stride != count || (bytes.size() - body) % stride != 0)
    throw bad("the body does not hold " + std::to_string(count) + " vertices");
  for (uint64_t v = 0; v < count; ++v) {
    const char* r = bytes.data() + body + v * stride;
    auto index = [&](size_t o) {
      const double i = std::round(double(get<float>(r + o)) / d.leaf - 0.5);
      if (!(std::fabs(i) < 2147483647.0)) throw bad("vertex " + std::to_string(v) + " lies outside the voxel lattice");
      return int32_t(i);
    };
    const Index3 voxel{index(ox), index(oy), index(oz)};
    const Vec3 normal{get<double>(r + onx), get<double>(r + ony), get<double>(r + onz)};
    if (const uint8_t by = d.has_filters ? get<uint8_t>(r + ofiltered) : 0) {
      if (by > (kFilteredByCone | kFilteredByReach))
        throw bad("vertex " + std::to_string(v) + " has filtered " + std::to_string(by));
      d.filtered_voxels.push_back(voxel);
      d.filtered_normals.push_back(normal);
      d.filtered_by.push_back(by);
      continue;
    }
    d.voxels.push_back(voxel);
    d.normals.push_back(normal);
    d.value.push_back(get<double>(r + os));
    d.best_roll.push_back(get<uint8_t>(r + ob));
    if (d.best_roll.back() >= d.rolls)
      throw bad("vertex " + std::to_string(v) + " has best_roll " + std::to_string(d.best_roll.back()) + " of " +
                std::to_string(d.rolls) + " rolls");
    for (size_t o : orolls) d.roll_scores.push_back(get<double>(r + o));
    for (size_t o : ocorridor) d.corridor_failed.push_back(get<uint8_t>(r + o));
  }
  return d;
}

}  // namespace graspmap::io
