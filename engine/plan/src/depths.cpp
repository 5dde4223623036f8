#include "graspmap/plan/depths.hpp"

#include <cmath>
#include <stdexcept>

#include "graspmap/core/text.hpp"
#include "plan_internal.hpp"

namespace graspmap {

std::string depths_problem(const std::vector<double>& depths) {
  if (depths.size() > kMaxDepths)
    return std::to_string(depths.size()) + " depths are listed, at most " + std::to_string(kMaxDepths) + " may be";
  for (size_t i = 0; i < depths.size(); ++i) {
    if (!std::isfinite(depths[i]))
      return "item " + std::to_string(i + 1) + " is not a finite number of metres";
    for (size_t j = 0; j < i; ++j)
      if (depths[j] == depths[i])
        return exact_text(depths[i]) + " is listed twice (items " + std::to_string(j + 1) + " and " +
               std::to_string(i + 1) + "); list each depth once";
  }
  return "";
}

namespace plan_detail {

void check_depths(const std::vector<double>& depths) {
  const std::string problem = depths_problem(depths);
  if (!problem.empty()) throw std::runtime_error("depths: " + problem);
}

}  // namespace plan_detail

}  // namespace graspmap
