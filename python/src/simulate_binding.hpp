// graspmap.simulate: capture trials through the simulate facade
// (graspmap/plan/simulate.hpp), where the engine was built with MuJoCo.
#pragma once

#include <pybind11/pybind11.h>

namespace graspmap::python {

// Adds `simulate` (and `has_simulate`) to the extension.
void add_simulate(pybind11::module_& m);

}  // namespace graspmap::python
