#include "result_arrays.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "graspmap/io/grasps_json.hpp"
#include "graspmap/plan/plan_outputs.hpp"

namespace py = pybind11;

namespace graspmap::python {

namespace {

template <class T>
py::array_t<T> array_of(std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  std::fill(a.mutable_data(), a.mutable_data() + a.size(), T{});
  return a;
}

void put_vec(double* row, const Vec3& v) { row[0] = v.x, row[1] = v.y, row[2] = v.z; }

}  // namespace

py::dict voxel_arrays(const PlanResult& result) {
  const PreparedTarget& t = result.prepared->target;
  const std::vector<uint32_t>& swept = result.sweep.voxels;
  const py::ssize_t n = py::ssize_t(swept.size());
  auto voxels = array_of<int32_t>({n, 3});
  auto centres = array_of<double>({n, 3});
  auto normals = array_of<double>({n, 3});
  for (py::ssize_t v = 0; v < n; ++v) {
    const Index3 idx = t.surface.voxels[swept[size_t(v)]];
    int32_t* row = voxels.mutable_data(v, 0);
    row[0] = idx.i, row[1] = idx.j, row[2] = idx.k;
    put_vec(centres.mutable_data(v, 0), voxel_centre(idx, t.leaf));
    put_vec(normals.mutable_data(v, 0), t.surface.normals[swept[size_t(v)]]);
  }
  py::dict d;
  d["voxels"] = voxels;
  d["centres"] = centres;
  d["normals"] = normals;
  return d;
}

py::dict grasp_arrays(const PlanResult& result, size_t m) {
  const std::vector<RankedGrasp>& grasps = result.metrics[m].grasps;
  const py::ssize_t k = py::ssize_t(grasps.size());
  auto rank = array_of<uint32_t>({k});
  auto score = array_of<double>({k});
  auto voxel = array_of<int32_t>({k, 3});
  auto pose = array_of<double>({k, 4, 4});
  auto quaternion = array_of<double>({k, 4});
  auto roll = array_of<double>({k});
  auto roll_index = array_of<uint32_t>({k});
  auto com_distance = array_of<double>({k});
  const uint32_t computed = computed_terms(result.prepared->setup);
  py::dict terms;
  std::vector<py::array_t<uint32_t>> term_columns;
  for (const TermField& f : term_fields(ProbeTerms{}))
    if (computed & f.bit) {
      term_columns.push_back(array_of<uint32_t>({k}));
      terms[f.name] = term_columns.back();
    }
  for (py::ssize_t g = 0; g < k; ++g) {
    const io::GraspRecord r = grasp_record(result, m, grasps[size_t(g)]);
    rank.mutable_at(g) = r.rank;
    score.mutable_at(g) = r.score;
    int32_t* v = voxel.mutable_data(g, 0);
    v[0] = r.voxel.i, v[1] = r.voxel.j, v[2] = r.voxel.k;
    // Columns: closing (x), approach (y), binormal (z), origin; the last row 0 0 0 1.
    const Vec3* cols[4] = {&r.frame.x, &r.frame.y, &r.frame.z, &r.frame.o};
    for (int c = 0; c < 4; ++c) {
      pose.mutable_at(g, 0, c) = cols[c]->x;
      pose.mutable_at(g, 1, c) = cols[c]->y;
      pose.mutable_at(g, 2, c) = cols[c]->z;
    }
    pose.mutable_at(g, 3, 3) = 1;
    for (int q = 0; q < 4; ++q) quaternion.mutable_at(g, q) = r.quaternion_wxyz[size_t(q)];
    roll.mutable_at(g) = r.roll_deg;
    roll_index.mutable_at(g) = r.roll_index;
    com_distance.mutable_at(g) = r.com_distance;
    size_t column = 0;
    for (const TermField& f : term_fields(r.terms))
      if (computed & f.bit) term_columns[column++].mutable_at(g) = f.value;
  }
  py::dict d;
  d["rank"] = rank;
  d["score"] = score;
  d["voxel"] = voxel;
  d["pose"] = pose;
  d["quaternion"] = quaternion;
  d["roll"] = roll;
  d["roll_index"] = roll_index;
  d["terms"] = terms;
  d["com_distance"] = com_distance;
  return d;
}

py::dict metric_arrays(const PlanResult& result, size_t m) {
  const SelectedMetric& met = result.prepared->metrics[m];
  const MetricResult& mr = result.metrics[m];
  const uint32_t rolls = result.sweep.rolls;
  const py::ssize_t n = py::ssize_t(result.sweep.voxels.size());
  auto scores = array_of<double>({n, py::ssize_t(rolls)});
  std::copy(result.sweep.scores[m].begin(), result.sweep.scores[m].end(), scores.mutable_data());
  auto map = array_of<double>({n});
  std::copy(mr.map.value.begin(), mr.map.value.end(), map.mutable_data());
  auto best_roll = array_of<uint8_t>({n});
  std::copy(mr.map.best_roll.begin(), mr.map.best_roll.end(), best_roll.mutable_data());
  py::dict params;
  for (const auto& kv : met.params()) params[py::str(kv.first)] = kv.second;
  py::dict d;
  d["name"] = met.name;
  d["id"] = met.id;
  d["params"] = params;
  d["scores"] = scores;
  d["map"] = map;
  d["best_roll"] = best_roll;
  if (!result.fragile_voxel.empty()) {
    auto fragile = array_of<bool>({n});
    for (py::ssize_t v = 0; v < n; ++v) fragile.mutable_at(v) = result.fragile_voxel[size_t(v)] != 0;
    d["fragile"] = fragile;
  }
  d["grasps"] = grasp_arrays(result, m);
  return d;
}

}  // namespace graspmap::python
