// The files of a finished plan, shared by `plan` and `update`: the summary,
// every exporter's files per metric and, when given, the state file, all
// committed together (or none).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "graspmap/io/run_state.hpp"
#include "graspmap/plan/calibration.hpp"
#include "graspmap/plan/plan.hpp"
#include "options.hpp"

namespace graspmap::app {

// --calibration: each metric's curve under the run's gripper, refused
// before the sweep when the file lacks one; empty without the flag.
std::vector<const CalibrationCurve*> calibration_curves(const std::optional<Calibration>& cal, const RunOptions& o,
                                                        const PreparedPlan& job);

// Prints the summary (and `summary_note`, a line after it, when not empty)
// unless quiet, writes and commits the outputs; returns the exit status.
int write_plan_outputs(const PlanResult& result, const PlanRequest& request, const RunOptions& o,
                       const std::vector<const CalibrationCurve*>& curves, const io::RunState* state,
                       const std::string& summary_note);

}  // namespace graspmap::app
