#include "targets.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "graspmap/core/text.hpp"

namespace py = pybind11;

namespace graspmap::python {

namespace {

[[noreturn]] void value_error(const std::string& what) { throw py::value_error(what); }

std::shared_ptr<VoxelSet> voxels_of_occupancy(const py::array& a, double leaf, const py::object& origin) {
  if (a.ndim() != 3) value_error("an occupancy target must be a bool array of shape (X, Y, Z)");
  if (std::isnan(leaf)) value_error("an occupancy target needs leaf=H, the edge of one voxel in metres");
  double o[3] = {0, 0, 0};
  if (!origin.is_none()) {
    const std::vector<double> v = origin.cast<std::vector<double>>();
    if (v.size() != 3) value_error("origin must be three numbers (metres)");
    for (int d = 0; d < 3; ++d) o[d] = v[size_t(d)];
  }
  Index3 base{};
  int32_t* b[3] = {&base.i, &base.j, &base.k};
  for (int d = 0; d < 3; ++d) {
    const double cells = o[d] / leaf;
    const double whole = std::round(cells);
    if (!std::isfinite(cells) || std::abs(cells - whole) > 1e-6 * std::max(1.0, std::abs(whole)) ||
        std::abs(whole) > 1e9)
      value_error("origin " + number_text(o[d]) + " is not a whole number of leaves (" + exact_text(leaf) +
                  " m): voxel [0, 0, 0] must lie on the lattice, its minimum corner at a multiple of the leaf");
    *b[d] = int32_t(whole);
  }
  auto occ = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!occ) value_error("an occupancy target must be a bool array of shape (X, Y, Z)");
  auto r = occ.unchecked<3>();
  auto set = std::make_shared<VoxelSet>();
  set->leaf = leaf;
  for (py::ssize_t k = 0; k < r.shape(2); ++k)
    for (py::ssize_t j = 0; j < r.shape(1); ++j)
      for (py::ssize_t i = 0; i < r.shape(0);) {
        if (!r(i, j, k)) {
          ++i;
          continue;
        }
        py::ssize_t end = i;
        while (end < r.shape(0) && r(end, j, k)) ++end;
        VoxelBox box;
        box.min = {base.i + int32_t(i), base.j + int32_t(j), base.k + int32_t(k)};
        box.size[0] = uint32_t(end - i);
        set->boxes.push_back(box);
        i = end;
      }
  return set;
}

// A binary PCD of the points (x, y, z as 4-byte floats, what the cloud reader reads).
std::string write_points_pcd(const py::array& a, const std::string& folder) {
  auto pts = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!pts || pts.ndim() != 2 || pts.shape(1) != 3) value_error("a point cloud target must be an array of shape (N, 3)");
  const py::ssize_t n = pts.shape(0);
  if (n == 0) value_error("the point cloud target has no points");
  const std::string path = folder + "/points.pcd";
  std::ofstream f(path, std::ios::binary);
  f << "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << n << "\nHEIGHT 1\n"
    << "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
  auto r = pts.unchecked<2>();
  for (py::ssize_t p = 0; p < n; ++p)
    for (int d = 0; d < 3; ++d) {
      const float v = float(r(p, d));
      f.write(reinterpret_cast<const char*>(&v), sizeof v);
    }
  if (!f.flush()) throw std::runtime_error("cannot write the point cloud to '" + path + "'; check free disk space");
  return path;
}

}  // namespace

ScratchFolder::ScratchFolder() {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/graspmap-python-XXXXXX";
  if (!::mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder under '" + pattern + "'");
  path_ = pattern;
}

ScratchFolder::~ScratchFolder() {
  std::remove((path_ + "/points.pcd").c_str());
  std::remove(path_.c_str());
}

PythonTarget python_target(const py::object& target, double leaf, const py::object& origin,
                           const std::vector<std::string>& reader_options) {
  PythonTarget t;
  t.sources.options = reader_options;
  if (py::isinstance<py::str>(target) || py::hasattr(target, "__fspath__")) {
    const std::string s = py::str(py::module_::import("os").attr("fspath")(target));
    t.sources.sources = {s};
    t.sources.leaf = leaf;
    if (s.rfind("builtin:", 0) != 0) t.files.push_back(s);
    return t;
  }
  const py::array a = py::array::ensure(target);
  if (!a) value_error("target must be a path, a builtin: source, a bool occupancy array (X, Y, Z) or points (N, 3)");
  if (a.dtype().kind() == 'b') {
    if (!reader_options.empty()) value_error("reader_options apply to files and point clouds, not to an occupancy array");
    t.sources.given_voxels = voxels_of_occupancy(a, leaf, origin);
    t.sources.source_name = "occupancy array " + std::to_string(a.shape(0)) + "x" + std::to_string(a.shape(1)) + "x" +
                            std::to_string(a.shape(2));
    t.sources.sources = {t.sources.source_name};
    return t;
  }
  if (std::isnan(leaf)) value_error("a point cloud target needs leaf=H, the edge of one voxel in metres");
  if (!origin.is_none()) value_error("origin applies to an occupancy array; a point cloud's points are in metres");
  t.scratch = std::make_shared<ScratchFolder>();
  t.sources.sources = {write_points_pcd(a, t.scratch->path())};
  t.sources.reader = "cloud";
  t.sources.leaf = leaf;
  t.sources.source_name = "point array of " + std::to_string(a.shape(0)) + " points";
  return t;
}

py::tuple occupancy_of(const VoxelSet& set) {
  const IndexBounds b = bounds_of(set);
  if (b.empty) value_error("the target has no occupied voxel");
  const py::ssize_t nx = b.hi.i - b.lo.i + 1, ny = b.hi.j - b.lo.j + 1, nz = b.hi.k - b.lo.k + 1;
  py::array_t<bool> occ({nx, ny, nz});
  std::fill(occ.mutable_data(), occ.mutable_data() + occ.size(), false);
  auto w = occ.mutable_unchecked<3>();
  for (const VoxelBox& x : set.boxes)
    for (uint32_t k = 0; k < x.size[2]; ++k)
      for (uint32_t j = 0; j < x.size[1]; ++j)
        for (uint32_t i = 0; i < x.size[0]; ++i)
          w(x.min.i - b.lo.i + i, x.min.j - b.lo.j + j, x.min.k - b.lo.k + k) = true;
  const double h = set.leaf;
  return py::make_tuple(occ, h, py::make_tuple(b.lo.i * h, b.lo.j * h, b.lo.k * h));
}

}  // namespace graspmap::python
