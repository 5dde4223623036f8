// The command line's options, shared by plan and local (docs/cli.md).
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace graspmap::app {

struct RunOptions {
  std::string target = "builtin:satellite";
  std::string reader;
  std::string gripper = "robotiq-2f85";
  std::string metric = "7";
  std::vector<std::string> params;
  unsigned rolls = 4;
  double standoff = 0;
  unsigned top = 10;
  int threads = 0;
  std::string out = "graspmap-out";
  std::string backend = "cpu";      // cpu | reference
  bool quiet = false;
  std::vector<double> roi;          // xmin ymin zmin xmax ymax zmax
  double nms_radius = NAN;          // default W/2
  int normal_radius = 5;             // NormalParams{}.radius
  double leaf = NAN;                // reader option, when given
  std::vector<std::string> plugin_dirs;
  std::vector<double> at;           // local only
  std::vector<std::string> command; // argv, for the outputs
};

int run_plan(const RunOptions& o);
int run_local(const RunOptions& o);
int run_info(const RunOptions& o);
int run_plugins(const std::vector<std::string>& plugin_dirs);
int run_grippers();

}  // namespace graspmap::app
