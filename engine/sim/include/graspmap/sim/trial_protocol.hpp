// The capture-trial protocol of ../shared/spec/simulate.md, sections 1 and 2:
// every parameter with its default, settable by name (`--trial-param
// NAME=VALUE`) and listed in order for the outputs to echo.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace graspmap::sim {

struct TrialProtocol {
  double timestep = 0.002;     // s
  double friction = 0.5;       // sliding
  double torsion = 0.005;      // m, torsional friction (condim 4)
  std::optional<double> mass;  // kg; unset: density x occupied volume
  double density = 200;        // kg/m^3
  double crop = 1.5;           // x the gripper's reach
  double grip_force = 60;      // N per jaw
  double close_s = 0.3;        // s
  double settle_s = 0.2;       // s
  double ramp_s = 0.5;         // s
  double hold_s = 0.25;        // s
  double force_max = 20;       // N
  double torque_max = 0.5;     // N m
  double slip_m = 0.005;       // m
  double slip_deg = 5;         // degrees

  // Sets one parameter from its text; throws std::runtime_error (one line)
  // naming the parameter for an unknown name, a value that is not a number,
  // NaN or out of range.
  void set(const std::string& name, const std::string& value);
  // "NAME=VALUE", as --trial-param takes it.
  void set_assignment(const std::string& assignment);
  // Every parameter in the spec's order; `mass` is absent when unset.
  std::vector<std::pair<std::string, double>> parameters() const;
};

// The names `set` accepts, in the spec's order.
const std::vector<std::string>& trial_parameter_names();

}  // namespace graspmap::sim
