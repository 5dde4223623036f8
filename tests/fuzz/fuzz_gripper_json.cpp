// Gripper files (docs/grippers.md): io::parse_gripper_json. Whatever the
// bytes, it refuses with std::runtime_error or returns a gripper that
// validate_gripper accepts, with finite dimensions and reach.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "graspmap/io/gripper_file.hpp"

using namespace graspmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Gripper g;
  try {
    g = io::parse_gripper_json(text, "fuzz.json");
  } catch (const std::exception&) {
    return 0;
  }
  try {
    validate_gripper(g);
  } catch (const std::exception& e) {
    fuzz::broken(std::string("parse_gripper_json returned a gripper validate_gripper refuses: ") + e.what());
  }
  if (!std::isfinite(g.width) || !std::isfinite(g.depth) || !std::isfinite(g.thickness) || !std::isfinite(g.reach()))
    fuzz::broken("an accepted gripper has a non-finite dimension");
  return 0;
}
