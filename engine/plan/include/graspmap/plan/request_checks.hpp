// The ranges of a request's numbers and the choices of its names, and the
// words that refuse a value outside them, in the command's flags
// (docs/cli.md): the command's option table and every other front end check
// the same limits and refuse with the same line.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/grid_layout.hpp"
#include "graspmap/plan/plan.hpp"

namespace graspmap {

// A value outside its range or a name that is not a choice.
struct InvalidRequest : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A whole-number option and its range.
struct WholeRange {
  const char* option;
  int64_t lo, hi;
};

// A real-number option (always finite) and its sign.
enum class NumberSign { Any, NonNegative, Positive };
struct RealRange {
  const char* option;
  NumberSign sign;
  const char* unit;  // "" for none
};

namespace request_limits {
inline constexpr WholeRange rolls{"--rolls", 1, 255};
inline constexpr WholeRange top{"--top", 1, UINT32_MAX};
inline constexpr WholeRange threads{"--threads", 0, INT32_MAX};
inline constexpr WholeRange normal_radius{"--normal-radius", 2, 8};
inline constexpr RealRange leaf{"--leaf", NumberSign::Positive, "metres"};
inline constexpr RealRange standoff{"--standoff", NumberSign::Any, "metres"};
inline constexpr RealRange nms_radius{"--nms-radius", NumberSign::NonNegative, "metres"};
inline constexpr RealRange mass{"--mass", NumberSign::Positive, "kg"};
inline constexpr RealRange density{"--density", NumberSign::Positive, "kg/m^3"};
}  // namespace request_limits

bool in_range(const WholeRange& r, int64_t v);
bool in_range(const RealRange& r, double v);

// "--rolls 0 is out of range: give a whole number from 1 to 255", with the
// value as given.
std::string whole_refusal(const WholeRange& r, const std::string& value);
std::string real_refusal(const RealRange& r, const std::string& value);
// "auto, dense or sparse"
std::string choice_list(const std::vector<std::string>& choices);
// "--layout 'tiled' is not one of auto, dense or sparse"
std::string choice_refusal(const std::string& option, const std::string& value, const std::vector<std::string>& choices);

// The names --layout and --backend take, in the order the command lists them.
const std::vector<std::string>& layout_choices();
const std::vector<std::string>& backend_choices();

// The numbers as given, before they are narrowed into a PlanRequest.
struct RequestNumbers {
  int64_t rolls = 4;
  int64_t top = 10;
  int64_t threads = 0;
  double standoff = 0;
  double nms_radius = NAN;     // NaN: the default
  int64_t normal_radius = 5;
  double leaf = NAN;           // NaN: none given
  std::optional<double> mass;
  double density = 200;
  std::vector<double> roi;     // empty or XMIN YMIN ZMIN XMAX YMAX ZMAX
  std::optional<Vec3> at;      // a one-voxel request's point
};

// Throws InvalidRequest for the first number out of its range.
void check_request_numbers(const RequestNumbers& n);

// --layout's and --backend's values; throw InvalidRequest for another name.
GridLayout layout_named(const std::string& name);
PlanBackend backend_named(const std::string& name);

}  // namespace graspmap
