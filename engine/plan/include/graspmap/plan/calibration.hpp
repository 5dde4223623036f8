// Calibrated scores (docs/outputs.md, "cal.json"): per metric and gripper,
// the monotone step function from a score to the probability that a capture
// trial under the stated protocol succeeds, fitted by isotonic regression
// (graspmap/sim/isotonic_calibration.hpp) over trials.json files
// (../shared/spec/simulate.md section 4). `graspmap calibrate` fits and
// writes one; `plan --calibration` reads one and looks scores up in it.
#pragma once

#include <string>
#include <vector>

#include "graspmap/sim/isotonic_calibration.hpp"

namespace graspmap {

// One metric under one gripper: its steps in ascending score order.
struct CalibrationCurve {
  std::string metric, gripper;
  std::vector<sim::CalibrationStep> steps;
};

// A trials file the fit read, named as given, with the SHA-256 of its bytes.
struct CalibrationInput {
  std::string path, sha256;
};

struct Calibration {
  // The protocol object of the trials, as compact JSON text: every input
  // carries the same one (a success means one thing per file).
  std::string protocol_json;
  std::vector<CalibrationInput> inputs;
  std::vector<CalibrationCurve> curves;  // ascending (gripper, metric)
};

// Fits one curve per (metric, gripper) over every trial of every file: a
// trial counts for each metric it carries a score of. Throws
// std::runtime_error, one line naming the file, for an unreadable or
// malformed trials file, files of different protocols, or no trials at all.
Calibration fit_calibration(const std::vector<std::string>& trials_paths);

// cal.json's bytes (format_version 1); parse_calibration checks them,
// throwing std::runtime_error with one line naming `path`; read_calibration
// reads the file first.
std::string encode_calibration(const Calibration& c);
Calibration parse_calibration(const std::string& text, const std::string& path);
Calibration read_calibration(const std::string& path);

// The curve of a metric and gripper, or nullptr.
const CalibrationCurve* find_curve(const Calibration& c, const std::string& metric, const std::string& gripper);

// The same, or std::runtime_error in one line naming `path` and the curves
// the file has.
const CalibrationCurve& require_curve(const Calibration& c, const std::string& path, const std::string& metric,
                                      const std::string& gripper);

// The calibrated probability of each score (sim::calibrated_probability).
std::vector<double> success_probabilities(const CalibrationCurve& curve, const std::vector<double>& scores);

}  // namespace graspmap
