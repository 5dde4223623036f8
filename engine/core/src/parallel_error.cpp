#include "graspmap/core/parallel_error.hpp"

#include <cstdlib>
#include <string>

namespace graspmap {

bool test_fault(const char* point) {
  static const std::string armed = [] {
    const char* e = std::getenv("GRASPMAP_TEST_FAULT");
    return std::string(e ? e : "");
  }();
  return !armed.empty() && armed == point;
}

}  // namespace graspmap
