// The protocol's parameters: the spec's defaults, set by name, one clear
// line for an unknown name, a non-number, NaN or an out-of-range value.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "graspmap/sim/trial_protocol.hpp"

namespace graspmap::sim {
namespace {

std::string error_of(const std::string& assignment) {
  TrialProtocol p;
  try {
    p.set_assignment(assignment);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(TrialProtocol, DefaultsAreTheSpecs) {
  const TrialProtocol p;
  EXPECT_EQ(p.timestep, 0.002);
  EXPECT_EQ(p.friction, 0.5);
  EXPECT_EQ(p.torsion, 0.005);
  EXPECT_FALSE(p.mass.has_value());
  EXPECT_EQ(p.density, 200);
  EXPECT_EQ(p.crop, 1.5);
  EXPECT_EQ(p.grip_force, 60);
  EXPECT_EQ(p.close_s, 0.3);
  EXPECT_EQ(p.settle_s, 0.2);
  EXPECT_EQ(p.ramp_s, 0.5);
  EXPECT_EQ(p.hold_s, 0.25);
  EXPECT_EQ(p.force_max, 20);
  EXPECT_EQ(p.torque_max, 0.5);
  EXPECT_EQ(p.slip_m, 0.005);
  EXPECT_EQ(p.slip_deg, 5);
}

TEST(TrialProtocol, SetsByName) {
  TrialProtocol p;
  p.set_assignment("grip_force=80");
  p.set("mass", "1250.5");
  p.set("slip_deg", "2.5e0");
  EXPECT_EQ(p.grip_force, 80);
  EXPECT_EQ(p.mass, 1250.5);
  EXPECT_EQ(p.slip_deg, 2.5);
}

TEST(TrialProtocol, ParametersListEveryNameInOrder) {
  TrialProtocol p;
  auto names = [](const TrialProtocol& q) {
    std::vector<std::string> n;
    for (const auto& [name, value] : q.parameters()) n.push_back(name);
    return n;
  };
  std::vector<std::string> without_mass = trial_parameter_names();
  without_mass.erase(std::find(without_mass.begin(), without_mass.end(), "mass"));
  EXPECT_EQ(names(p), without_mass);
  p.mass = 3.0;
  EXPECT_EQ(names(p), trial_parameter_names());
  EXPECT_EQ(p.parameters()[0], (std::pair<std::string, double>("timestep", 0.002)));
}

TEST(TrialProtocol, RefusesInOneLine) {
  EXPECT_EQ(error_of("grip=60").rfind("unknown trial parameter 'grip'; known: timestep, friction,", 0), 0u)
      << error_of("grip=60");
  EXPECT_EQ(error_of("friction=nan"), "trial parameter friction=nan: must be finite");
  EXPECT_EQ(error_of("friction=inf"), "trial parameter friction=inf: must be finite");
  EXPECT_EQ(error_of("friction=0.5x"), "trial parameter friction=0.5x: not a number");
  EXPECT_EQ(error_of("friction="), "trial parameter friction=: not a number");
  EXPECT_EQ(error_of("mass=-1"), "trial parameter mass=-1: out of range (0, 1e+12]");
  EXPECT_EQ(error_of("timestep=0.5"), "trial parameter timestep=0.5: out of range (0, 0.01]");
  EXPECT_EQ(error_of("slip_deg=0"), "trial parameter slip_deg=0: out of range (0, 180]");
  EXPECT_EQ(error_of("grip_force"), "trial parameter 'grip_force': expected NAME=VALUE");
  EXPECT_EQ(error_of("=3"), "trial parameter '=3': expected NAME=VALUE");
}

}  // namespace
}  // namespace graspmap::sim
