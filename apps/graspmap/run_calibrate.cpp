// `graspmap calibrate TRIALS.json... -o cal.json`: parses, fits through the
// plan layer (graspmap/plan/calibration.hpp), writes, prints.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "graspmap/io/atomic_file.hpp"
#include "graspmap/plan/calibration.hpp"
#include "options.hpp"

namespace graspmap::app {

namespace {

struct CalibrateOptions {
  std::vector<std::string> trials;
  std::string output;
  bool quiet = false;
};

CalibrateOptions g_calibrate;

}  // namespace

CLI::App* add_calibrate_command(CLI::App& app) {
  CalibrateOptions& o = g_calibrate;
  auto* c = app.add_subcommand("calibrate",
                               "fit score -> success probability per metric and gripper from trials.json files");
  c->add_option("trials", o.trials, "trials.json files of `graspmap simulate` (one protocol)")->required();
  c->add_option("-o,--output", o.output, "the cal.json to write")->required();
  c->add_flag("--quiet", o.quiet, "no summary");
  return c;
}

int run_calibrate() {
  const CalibrateOptions& o = g_calibrate;
  const Calibration cal = fit_calibration(o.trials);
  io::write_file_atomically(o.output, encode_calibration(cal));
  if (o.quiet) return 0;
  std::printf("calibrated %zu curve%s from %zu trials file%s\n", cal.curves.size(), cal.curves.size() == 1 ? "" : "s",
              cal.inputs.size(), cal.inputs.size() == 1 ? "" : "s");
  for (const CalibrationCurve& k : cal.curves) {
    size_t trials = 0, successes = 0;
    for (const sim::CalibrationStep& s : k.steps) trials += s.trials, successes += s.successes;
    std::printf("  %-28s %-14s %6zu trials, %6zu successes, %3zu steps, p %.3f .. %.3f\n", k.metric.c_str(),
                k.gripper.c_str(), trials, successes, k.steps.size(), k.steps.front().probability(),
                k.steps.back().probability());
  }
  std::printf("wrote %s\n", o.output.c_str());
  return 0;
}

}  // namespace graspmap::app
