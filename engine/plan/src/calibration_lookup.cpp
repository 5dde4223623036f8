// Looking scores up in a cal.json's curves.
#include <stdexcept>

#include "graspmap/plan/calibration.hpp"

namespace graspmap {

const CalibrationCurve* find_curve(const Calibration& c, const std::string& metric, const std::string& gripper) {
  for (const CalibrationCurve& k : c.curves)
    if (k.metric == metric && k.gripper == gripper) return &k;
  return nullptr;
}

const CalibrationCurve& require_curve(const Calibration& c, const std::string& path, const std::string& metric,
                                      const std::string& gripper) {
  if (const CalibrationCurve* k = find_curve(c, metric, gripper)) return *k;
  std::string has;
  for (const CalibrationCurve& k : c.curves) has += (has.empty() ? "" : ", ") + k.metric + " with " + k.gripper;
  throw std::runtime_error("calibration '" + path + "' has no curve for metric " + metric + " with gripper " +
                           gripper + " (it has " + (has.empty() ? "none" : has) +
                           "); calibrate trials of this metric and gripper");
}

std::vector<double> success_probabilities(const CalibrationCurve& curve, const std::vector<double>& scores) {
  std::vector<double> p;
  p.reserve(scores.size());
  for (double s : scores) p.push_back(sim::calibrated_probability(curve.steps, s));
  return p;
}

}  // namespace graspmap
