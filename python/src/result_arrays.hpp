// A finished plan as numpy arrays, each copied once from the PlanResult.
#pragma once

#include <pybind11/pybind11.h>

#include "graspmap/plan/plan.hpp"

namespace graspmap::python {

// voxels (N, 3) int32, centres (N, 3), normals (N, 3) of the mapped voxels.
pybind11::dict voxel_arrays(const PlanResult& result);

// Metric `m`: name, id, params, scores (N, R), map (N,), best_roll (N,),
// fragile (N,) with a fragile specification, and grasps.
pybind11::dict metric_arrays(const PlanResult& result, size_t m);

// The grasps of metric `m`, best first: rank, score, voxel (K, 3), pose
// (K, 4, 4), quaternion (K, 4) w x y z, roll (K,) degrees, roll_index, terms
// (only those the run computed) and com_distance.
pybind11::dict grasp_arrays(const PlanResult& result, size_t m);

}  // namespace graspmap::python
