// Wiring shared by plan, local and info: plugins, target, gripper, guard.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/plugin_host.hpp"
#include "graspmap/target.hpp"
#include "options.hpp"

namespace graspmap::app {

struct Job {
  PluginRegistry plugins;
  std::vector<SelectedMetric> metrics;
  Gripper gripper;
  std::string gripper_model;  // what a voxel-model gripper reduced to; empty otherwise
  PreparedTarget target;
  std::string input_sha256;
};

// Prints plugin refusals to stderr (one line each) unless quiet.
void report_plugin_notes(const PluginRegistry& reg, bool quiet);

// Validates the numeric options that CLI11 cannot (ranges); throws.
void validate_options(const RunOptions& o);

// Everything up to the sweep. `with_metrics` false for `info`.
std::unique_ptr<Job> prepare_job(const RunOptions& o, bool with_metrics);

// True once SIGINT or SIGTERM arrived (installed by prepare_job).
const std::atomic<bool>& interrupted();

// The one line for a std::bad_alloc that reached a command (every rank's).
const char* out_of_memory_line();

std::string fmt(double v, int precision = 6);
// The shortest decimal form that reads back to the same double.
std::string exact(double v);

}  // namespace graspmap::app
