// PlanRequest::depths: the standoffs every candidate is scored at.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace graspmap {

// At most 255 depths: a candidate's chosen depth is one byte.
constexpr size_t kMaxDepths = 255;

// "" when `depths` are at most kMaxDepths finite standoffs, each listed
// once; else what is wrong, in a few words ("-0.02 is listed twice (items
// 2 and 4)"), for a caller to prefix with its own name of the list.
std::string depths_problem(const std::vector<double>& depths);

}  // namespace graspmap
