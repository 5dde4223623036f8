// The keyword arguments of graspmap.plan / local / simulate (a dict from the
// package's __init__.py) as a PlanRequest, checked as the command checks
// its flags.
#pragma once

#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/plan/plan.hpp"
#include "targets.hpp"

namespace graspmap::python {

// A preset or gripper file by name, or a box gripper given (a
// graspmap.Gripper's JSON, read as a gripper file's).
struct GripperSpec {
  std::string preset_or_file;
  std::optional<Gripper> given;
};
GripperSpec gripper_spec(const pybind11::object& gripper);

struct PythonRequest {
  PythonTarget target;             // keeps a point cloud's file while it is read
  PlanRequest request;
  std::vector<std::string> files;  // the files named: a failure while one is missing is FileNotFoundError
};

// Keys: target, gripper, metric, leaf (NaN: none), rolls, threads, layout,
// backend, standoff, roi (None or six numbers), params, top, nms_radius (NaN:
// W/2), normal_radius, origin, reader_options, fragile, mass (None), density,
// plugin_dirs, at (None or a point). Raises ValueError with the command's line.
PythonRequest python_request(const pybind11::dict& args);

}  // namespace graspmap::python
