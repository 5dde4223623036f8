#include "graspmap/sim/trial_protocol.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace graspmap::sim {

namespace trial_protocol_internal {

// Every parameter is positive and at most `max`: a friction coefficient
// above 10 or a step above 10 ms is a typo, not physics.
struct Field {
  const char* name;
  double TrialProtocol::*member;  // null for `mass`, which is optional
  double max;
};

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"timestep", &TrialProtocol::timestep, 0.01},
      {"friction", &TrialProtocol::friction, 10},
      {"torsion", &TrialProtocol::torsion, 1},
      {"mass", nullptr, 1e12},
      {"density", &TrialProtocol::density, 1e6},
      {"crop", &TrialProtocol::crop, 100},
      {"grip_force", &TrialProtocol::grip_force, 1e6},
      {"close_s", &TrialProtocol::close_s, 100},
      {"settle_s", &TrialProtocol::settle_s, 100},
      {"ramp_s", &TrialProtocol::ramp_s, 100},
      {"hold_s", &TrialProtocol::hold_s, 100},
      {"force_max", &TrialProtocol::force_max, 1e6},
      {"torque_max", &TrialProtocol::torque_max, 1e6},
      {"slip_m", &TrialProtocol::slip_m, 1},
      {"slip_deg", &TrialProtocol::slip_deg, 180},
  };
  return f;
}

std::string shortest(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double parse_value(const std::string& name, const std::string& text, double max) {
  const std::string where = "trial parameter " + name + "=" + text;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    throw std::runtime_error(where + ": not a number");
  if (!std::isfinite(v)) throw std::runtime_error(where + ": must be finite");
  if (!(v > 0) || v > max)
    throw std::runtime_error(where + ": out of range (0, " + shortest(max) + "]");
  return v;
}

}  // namespace trial_protocol_internal

const std::vector<std::string>& trial_parameter_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& f : trial_protocol_internal::fields()) n.push_back(f.name);
    return n;
  }();
  return names;
}

void TrialProtocol::set(const std::string& name, const std::string& value) {
  using namespace trial_protocol_internal;
  for (const Field& f : fields()) {
    if (name != f.name) continue;
    const double v = parse_value(name, value, f.max);
    if (f.member) this->*f.member = v;
    else mass = v;
    return;
  }
  std::string known;
  for (const std::string& n : trial_parameter_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::runtime_error("unknown trial parameter '" + name + "'; known: " + known);
}

void TrialProtocol::set_assignment(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::runtime_error("trial parameter '" + assignment + "': expected NAME=VALUE");
  set(assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::vector<std::pair<std::string, double>> TrialProtocol::parameters() const {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& f : trial_protocol_internal::fields()) {
    if (f.member) out.emplace_back(f.name, this->*f.member);
    else if (mass) out.emplace_back(f.name, *mass);
  }
  return out;
}

}  // namespace graspmap::sim
