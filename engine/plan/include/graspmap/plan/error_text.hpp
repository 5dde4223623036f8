// The one line a refusal prints: the engine's typed errors worded in the
// command line's terms (the flags that change the outcome).
#pragma once

#include <exception>
#include <string>

#include "graspmap/core/geometry.hpp"
#include "graspmap/plan/plan_refused.hpp"

namespace graspmap {

// The line after "graspmap: error: " for any exception that reached a command.
std::string error_line(const std::exception& e);

// The line for a std::bad_alloc that reached a command (every rank's).
const char* out_of_memory_line();

// The refusals of a one-voxel request's point `at` (PlanRequest::at), worded
// with the command's --at.
std::string point_line(const PointOutsideGrid& e, const Vec3& at);
std::string point_line(const PointNotOnSurface& e, const Vec3& at);

}  // namespace graspmap
