#include "graspmap/io/gripper_file.hpp"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "graspmap/core/memory_budget.hpp"
#include "graspmap/io/binvox.hpp"
#include "graspmap/io/octree_read.hpp"
#include "graspmap/io/voxel_set_sink.hpp"

namespace graspmap::io {

namespace {

double number_at(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw std::runtime_error(where + ": \"" + key + "\" must be a number (metres)");
  return j[key].get<double>();
}

Vec3 vec3_at(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
    throw std::runtime_error(where + ": \"" + key + "\" must be an array of 3 numbers");
  for (const auto& v : j[key])
    if (!v.is_number()) throw std::runtime_error(where + ": \"" + key + "\" must hold numbers");
  return {j[key][0].get<double>(), j[key][1].get<double>(), j[key][2].get<double>()};
}

// Shortest form that reads back exactly.
std::string num(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Nine significant digits: enough to tell a box from a bounding box, without
// the last-bit noise of a lattice bound (0.052000000000000005).
std::string short_num(double v) {
  std::ostringstream o;
  o.precision(9);
  o << v;
  return o.str();
}

std::string point(double x, double y, double z) {
  return "[" + short_num(x) + " " + short_num(y) + " " + short_num(z) + "]";
}

std::string extension_of(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// A signed model axis: "+x", "-y", "z".
bool parse_axis(const std::string& s, int& axis, int& sign) {
  std::string t = s;
  sign = 1;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    sign = t[0] == '-' ? -1 : 1;
    t = t.substr(1);
  }
  if (t.size() != 1 || t[0] < 'x' || t[0] > 'z') return false;
  axis = t[0] - 'x';
  return true;
}

ModelAxes axes_at(const nlohmann::json& j, const std::string& where) {
  ModelAxes ax;
  if (!j.contains("axes")) return ax;
  const std::string w = where + " \"axes\"";
  const auto& a = j["axes"];
  if (!a.is_object())
    throw std::runtime_error(w + " must be an object such as {\"closing\": \"+x\", \"approach\": \"+y\"}");
  int c = 0, cs = 1, p = 1, ps = 1;
  for (const auto& [key, axis, sign] : {std::tuple<const char*, int*, int*>{"closing", &c, &cs},
                                        std::tuple<const char*, int*, int*>{"approach", &p, &ps}}) {
    if (!a.contains(key)) continue;
    if (!a[key].is_string() || !parse_axis(a[key].get<std::string>(), *axis, *sign))
      throw std::runtime_error(w + ": \"" + key + "\" must be one of \"+x\", \"-x\", \"+y\", \"-y\", \"+z\", \"-z\"");
  }
  if (c == p)
    throw std::runtime_error(w + ": \"closing\" and \"approach\" must be different model axes");
  // The binormal is closing x approach: e_c x e_p = +-e_b, + when (c, p, b) is cyclic.
  const int b = 3 - c - p;
  const int cyclic = (p == (c + 1) % 3) ? 1 : -1;
  ax.axis[0] = c, ax.sign[0] = cs;
  ax.axis[1] = p, ax.sign[1] = ps;
  ax.axis[2] = b, ax.sign[2] = cs * ps * cyclic;
  return ax;
}

int32_t idx(const Index3& v, int a) { return a == 0 ? v.i : a == 1 ? v.j : v.k; }

std::string read_file_bytes(const std::string& path, const char* what) {
  struct stat sb;
  if (::stat(path.c_str(), &sb) != 0)
    throw std::runtime_error(std::string("cannot read ") + what + " '" + path + "': " + std::strerror(errno) +
                             "; check the path");
  if (!S_ISREG(sb.st_mode))
    throw std::runtime_error(std::string("cannot read ") + what + " '" + path + "': not a regular file");
  require_memory(uint64_t(sb.st_size), std::string("reading ") + what + " '" + path + "'");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(std::string("cannot read ") + what + " '" + path + "': " + std::strerror(errno) +
                             "; check that the file is readable");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Gripper parse_voxel_model_gripper(const nlohmann::json& j, const std::string& source, const std::string& where,
                                  std::string* summary) {
  if (j.contains("region") || j.contains("body"))
    throw std::runtime_error(where + ": give either \"region\" and \"body\" or \"voxel_model\" and "
                             "\"graspable_box\", not both (docs/grippers.md)");
  if (!j["voxel_model"].is_string() || j["voxel_model"].get<std::string>().empty())
    throw std::runtime_error(where + ": \"voxel_model\" must be the path of a .bt, .ot or .binvox file");
  if (!j.contains("graspable_box") || !j["graspable_box"].is_object())
    throw std::runtime_error(where + ": a \"voxel_model\" needs a \"graspable_box\" object with min and max "
                             "(metres, in the model's coordinates)");
  const std::string wb = where + " graspable_box";
  const Box box{vec3_at(j["graspable_box"], "min", wb), vec3_at(j["graspable_box"], "max", wb)};
  const ModelAxes axes = axes_at(j, where);
  // A relative model path is relative to the folder of the gripper file.
  std::filesystem::path model_path(j["voxel_model"].get<std::string>());
  if (model_path.is_relative()) model_path = std::filesystem::path(source).parent_path() / model_path;
  const std::string mp = model_path.string();
  const std::string name = j.contains("name") && j["name"].is_string() ? j["name"].get<std::string>() : source;
  VoxelSet model;
  try {
    model = read_voxel_model(mp);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  VoxelModelReduction red;
  Gripper g = gripper_from_voxel_model(model, box, axes, name, where + ", voxel model '" + mp + "'", &red);
  g.source = source;
  if (summary) {
    const auto format = model.info.find("format");
    *summary = "voxel model " + mp + " (" + (format != model.info.end() ? format->second : "voxels") + ", leaf " +
               num(red.leaf) + " m: " + std::to_string(red.body_voxels) + " body voxels in " +
               std::to_string(red.boxes) + " boxes)";
  }
  return g;
}

}  // namespace

bool is_voxel_model_path(const std::string& path) {
  const std::string e = extension_of(path);
  return e == ".bt" || e == ".ot" || e == ".binvox";
}

VoxelSet read_voxel_model(const std::string& path) {
  const std::string e = extension_of(path);
  if (e == ".bt" || e == ".ot") return read_octree_file(path);
  if (e != ".binvox")
    throw std::runtime_error("voxel model '" + path + "' is neither .bt, .ot nor .binvox; convert it with "
                             "`graspmap voxelize` (docs/readers.md)");
  const std::string bytes = read_file_bytes(path, "binvox");
  VoxelSet set;
  read_binvox(path, bytes, voxel_set_sink(set));
  return set;
}

Gripper gripper_from_voxel_model(const VoxelSet& model, const Box& gb, const ModelAxes& ax, const std::string& name,
                                 const std::string& where, VoxelModelReduction* reduction) {
  const double h = model.leaf;
  if (!(h > 0) || !std::isfinite(h))
    throw std::runtime_error(where + ": the model has no valid leaf size (" + num(h) + ")");
  const IndexBounds mb = bounds_of(model);
  if (mb.empty)
    throw std::runtime_error(where + ": the model has no occupied voxel; give a model whose occupied voxels "
                             "are the gripper's body");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(gb.lo[a]) || !std::isfinite(gb.hi[a]) || !(gb.lo[a] < gb.hi[a]))
      throw std::runtime_error(where + ": the graspable box " + point(gb.lo.x, gb.lo.y, gb.lo.z) + " .. " +
                               point(gb.hi.x, gb.hi.y, gb.hi.z) +
                               " is empty or not finite; give min < max on every axis (metres, model coordinates)");
  // The box must lie in the model's bounding box (a little rounding allowed).
  const double tol = 1e-6 * h;
  Vec3 mlo{idx(mb.lo, 0) * h, idx(mb.lo, 1) * h, idx(mb.lo, 2) * h};
  Vec3 mhi{(idx(mb.hi, 0) + 1.0) * h, (idx(mb.hi, 1) + 1.0) * h, (idx(mb.hi, 2) + 1.0) * h};
  for (int a = 0; a < 3; ++a)
    if (gb.lo[a] < mlo[a] - tol || gb.hi[a] > mhi[a] + tol)
      throw std::runtime_error(where + ": the graspable box " + point(gb.lo.x, gb.lo.y, gb.lo.z) + " .. " +
                               point(gb.hi.x, gb.hi.y, gb.hi.z) + " is not inside the model's bounding box " +
                               point(mlo.x, mlo.y, mlo.z) + " .. " + point(mhi.x, mhi.y, mhi.z) +
                               " (metres); give it in the model's coordinates (`graspmap info MODEL` prints them)");

  // Everything below is in the gripper's axes (before the origin shift): a
  // model cell c on an axis taken with sign -1 spans [-(c+1) h, -c h], cell -c-1.
  int64_t glo[3], n[3];
  double blo[3], bhi[3];
  for (int a = 0; a < 3; ++a) {
    const int p = ax.axis[a];
    const bool pos = ax.sign[a] > 0;
    glo[a] = pos ? int64_t(idx(mb.lo, p)) : -int64_t(idx(mb.hi, p)) - 1;
    n[a] = int64_t(idx(mb.hi, p)) - idx(mb.lo, p) + 1;
    blo[a] = pos ? gb.lo[p] : -gb.hi[p];
    bhi[a] = pos ? gb.hi[p] : -gb.lo[p];
  }
  const long double cells = (long double)n[0] * n[1] * n[2];
  constexpr uint64_t kMostCells = uint64_t(1) << 30;
  if (cells > (long double)kMostCells)
    throw std::runtime_error(where + ": the model spans " + std::to_string(n[0]) + " x " + std::to_string(n[1]) +
                             " x " + std::to_string(n[2]) + " voxels of " + num(h) +
                             " m, more than a gripper model needs; voxelise it at a coarser leaf");
  const uint64_t total = uint64_t(cells);
  require_memory(total, where + " (" + std::to_string(total) + " cells while reducing it)");
  // 0 empty, 1 body not yet in a box, 2 body in a box, 3 region.
  std::vector<uint8_t> st(total, 0);
  auto at = [&](int64_t i, int64_t j, int64_t k) { return size_t((k * n[1] + j) * n[0] + i); };
  auto inside = [&](int a, int64_t g) {
    const double c = (double(g) + 0.5) * h;
    return c >= blo[a] && c <= bhi[a];
  };
  VoxelModelReduction red;
  red.leaf = h;
  for (const VoxelBox& v : model.boxes)
    for (uint32_t dk = 0; dk < v.size[2]; ++dk)
      for (uint32_t dj = 0; dj < v.size[1]; ++dj)
        for (uint32_t di = 0; di < v.size[0]; ++di) {
          const int64_t m[3] = {int64_t(v.min.i) + di, int64_t(v.min.j) + dj, int64_t(v.min.k) + dk};
          int64_t g[3];
          for (int a = 0; a < 3; ++a) g[a] = ax.sign[a] > 0 ? m[ax.axis[a]] : -m[ax.axis[a]] - 1;
          const size_t c = at(g[0] - glo[0], g[1] - glo[1], g[2] - glo[2]);
          if (st[c] != 0) continue;  // overlapping boxes of one set count a voxel once
          ++red.occupied;
          if (inside(0, g[0]) && inside(1, g[1]) && inside(2, g[2])) {
            st[c] = 3;
            ++red.region;
          } else {
            st[c] = 1;
            ++red.body_voxels;
          }
        }
  if (red.body_voxels == 0)
    throw std::runtime_error(where + ": all " + std::to_string(red.occupied) +
                             " occupied voxels lie in the graspable box, so the gripper has no body; check the "
                             "box (metres, model coordinates)");

  // Greedy merge in scan order (closing fastest, then approach, then
  // binormal): from each body voxel not yet in a box, a run along x, grown
  // along y while the next row holds the same run, then along z while the
  // next layer holds the same rectangle. The growth may cross voxels that an
  // earlier box holds (a point in several body boxes counts once), so a
  // part that leans on a wider one (a finger on the palm) stays one box
  // instead of cutting the wider one up.
  const Vec3 o{(blo[0] + bhi[0]) / 2, blo[1], (blo[2] + bhi[2]) / 2};
  std::vector<Box> body;
  auto is_body = [&](int64_t i, int64_t j, int64_t k) {
    const uint8_t v = st[at(i, j, k)];
    return v == 1 || v == 2;
  };
  // Counting stops a little past the limit: the message needs the order of
  // magnitude, not every box of a model that is refused anyway.
  constexpr size_t kMostCounted = 16 * kMaxBodyBoxes;
  for (int64_t k = 0; k < n[2] && body.size() <= kMostCounted; ++k)
    for (int64_t j = 0; j < n[1] && body.size() <= kMostCounted; ++j)
      for (int64_t i = 0; i < n[0] && body.size() <= kMostCounted; ++i) {
        if (st[at(i, j, k)] != 1) continue;
        int64_t i1 = i, j1 = j, k1 = k;
        while (i1 + 1 < n[0] && is_body(i1 + 1, j, k)) ++i1;
        auto row_body = [&](int64_t jj, int64_t kk) {
          for (int64_t ii = i; ii <= i1; ++ii)
            if (!is_body(ii, jj, kk)) return false;
          return true;
        };
        while (j1 + 1 < n[1] && row_body(j1 + 1, k)) ++j1;
        auto layer_body = [&](int64_t kk) {
          for (int64_t jj = j; jj <= j1; ++jj)
            if (!row_body(jj, kk)) return false;
          return true;
        };
        while (k1 + 1 < n[2] && layer_body(k1 + 1)) ++k1;
        for (int64_t kk = k; kk <= k1; ++kk)
          for (int64_t jj = j; jj <= j1; ++jj)
            for (int64_t ii = i; ii <= i1; ++ii) st[at(ii, jj, kk)] = 2;
        body.push_back({{double(glo[0] + i) * h - o.x, double(glo[1] + j) * h - o.y, double(glo[2] + k) * h - o.z},
                        {double(glo[0] + i1 + 1) * h - o.x, double(glo[1] + j1 + 1) * h - o.y,
                         double(glo[2] + k1 + 1) * h - o.z}});
      }
  red.boxes = body.size();
  if (reduction) *reduction = red;
  if (body.size() > kMaxBodyBoxes)
    throw std::runtime_error(where + ": its " + std::to_string(red.body_voxels) + " body voxels (leaf " + num(h) +
                             " m) merge into " + (body.size() > kMostCounted ? "more than " : "") +
                             std::to_string(std::min(body.size(), kMostCounted)) + " boxes, more than the " +
                             std::to_string(kMaxBodyBoxes) +
                             " supported; voxelise it at a coarser leaf, simplify the model, or give the body as "
                             "boxes (docs/grippers.md)");
  Gripper g;
  g.name = name;
  g.source = where;
  g.width = bhi[0] - blo[0];
  g.depth = bhi[1] - blo[1];
  g.thickness = bhi[2] - blo[2];
  g.body = std::move(body);
  validate_gripper(g);
  return g;
}

Gripper parse_gripper_json(const std::string& text, const std::string& source, std::string* model) {
  if (model) model->clear();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("gripper file '" + source + "' is not valid JSON (" + e.what() +
                             "); see docs/grippers.md for the format");
  }
  const std::string where = "gripper file '" + source + "'";
  if (!j.is_object()) throw std::runtime_error(where + ": the top level must be an object");
  if (j.contains("voxel_model")) return parse_voxel_model_gripper(j, source, where, model);
  Gripper g;
  g.source = source;
  g.name = j.contains("name") && j["name"].is_string() ? j["name"].get<std::string>() : source;
  if (!j.contains("region") || !j["region"].is_object())
    throw std::runtime_error(where + ": needs a \"region\" object with width, depth, thickness "
                             "(or a \"voxel_model\" with a \"graspable_box\")");
  g.width = number_at(j["region"], "width", where + " region");
  g.depth = number_at(j["region"], "depth", where + " region");
  g.thickness = number_at(j["region"], "thickness", where + " region");
  if (j.contains("body")) {
    if (!j["body"].is_array()) throw std::runtime_error(where + ": \"body\" must be an array of boxes");
    for (size_t b = 0; b < j["body"].size(); ++b) {
      const auto& box = j["body"][b];
      std::string w = where + " body[" + std::to_string(b) + "]";
      if (!box.is_object()) throw std::runtime_error(w + " must be an object with min and max");
      g.body.push_back({vec3_at(box, "min", w), vec3_at(box, "max", w)});
    }
  }
  validate_gripper(g);
  return g;
}

Gripper load_gripper_file(const std::string& path, std::string* model) {
  if (is_voxel_model_path(path)) {
    const std::string file = std::filesystem::path(path).filename().string();
    throw std::runtime_error("gripper '" + path + "' is a voxel model, which needs its graspable box: give a "
                             "gripper file {\"voxel_model\": \"" + file +
                             "\", \"graspable_box\": {\"min\": [x,y,z], \"max\": [x,y,z]}} (docs/grippers.md)");
  }
  std::ifstream f(path, std::ios::binary);
  if (!f)
    throw std::runtime_error("unknown gripper '" + path +
                             "': it is neither a preset (simple, robotiq-2f85, yumi) nor a readable file");
  std::stringstream ss;
  ss << f.rdbuf();
  if (ss.str().size() > (1u << 20)) throw std::runtime_error("gripper file '" + path + "' is larger than 1 MiB");
  return parse_gripper_json(ss.str(), path, model);
}

Gripper resolve_gripper(const std::string& name, double leaf, std::string* model) {
  if (model) model->clear();
  if (is_gripper_preset(name)) return gripper_preset(name, leaf);
  return load_gripper_file(name, model);
}

}  // namespace graspmap::io
