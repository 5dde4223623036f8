// The files of `graspmap simulate` (../shared/spec/simulate.md, section 4):
// trials.json, trials.csv and summary.json as text, calibration.png as
// bytes, each the same for any thread count apart from the run's engine,
// run, seconds and trials_per_second.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "graspmap/plan/simulate.hpp"

namespace graspmap {

// What the outputs say of the run itself.
struct TrialsRun {
  std::string version;                // graspmap's
  std::vector<std::string> command;   // argv
  uint32_t top = 10;                  // K of success_rate_top_k
};

// trials.json, trials.csv, summary.json and calibration.png in `folder`,
// made first; all renamed into place only once every one is written and
// `cancel` (may be null) is not set (else Interrupted). Returns their paths.
std::vector<std::string> write_trial_outputs(const SimulateResult& s, const TrialsRun& run, const std::string& folder,
                                             const std::atomic<bool>* cancel);

std::string encode_trials_json(const SimulateResult& s, const TrialsRun& run);
std::string encode_trials_csv(const SimulateResult& s);
std::string encode_summary_json(const SimulateResult& s, const TrialsRun& run);
// Success rate per score bin, one line per metric, with the trial counts.
std::string encode_calibration_png(const SimulateResult& s);

}  // namespace graspmap
