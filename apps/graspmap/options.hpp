// The command line's options, shared by plan and local (docs/cli.md).
#pragma once

#include <cmath>
#include <cstdint>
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
  bool standoff_given = false;      // --standoff appeared (it excludes --depths)
  std::string depths;               // --depths D1,D2,... as given
  bool depths_given = false;
  unsigned top = 10;
  int threads = 0;
  std::string out = "graspmap-out";
  std::string backend = "cpu";      // cpu | reference | cuda | mpi (plan only, ranks.hpp)
  bool quiet = false;
  std::vector<std::string> fragile;  // --fragile values (repeatable)
  double approach_clearance = 0;    // --approach-clearance L, metres; 0: no corridor
  std::vector<double> approach_cone;  // plan only: --approach-cone AX AY AZ DEG
  std::vector<double> reach;          // plan only: --reach X Y Z R
  std::vector<double> roi;          // xmin ymin zmin xmax ymax zmax
  double nms_radius = NAN;          // default W/2
  int normal_radius = 5;             // NormalParams{}.radius
  double leaf = NAN;                // reader option, when given
  // Targets and reader flags (targets.hpp, docs/readers.md).
  std::vector<std::string> targets;  // every --target; empty: `target`
  uint32_t voxels = 0;              // --voxels N instead of --leaf
  std::string units;                // --units
  double scale = NAN;               // --scale
  std::string transform;            // --transform
  bool register_views = false;      // --register (ICP of several clouds)
  std::vector<std::string> reader_options;  // --reader-option KEY=VALUE
  std::string output;               // voxelize: -o OUT.bt
  std::string layout = "auto";      // --layout auto|dense|sparse (grid_layout.hpp)
  uint64_t max_memory = 0;          // --max-memory BYTES; 0: the memory available now
  std::vector<std::string> plugin_dirs;
  std::vector<double> at;           // local only
  std::string formats;              // plan only: exporter formats, "" = all found
  std::string calibration;          // plan only: --calibration cal.json, "" = none
  bool state = false;               // plan, update: --state (state.gmstate next to the map)
  std::string from;                 // update: --from RUN_DIR
  std::vector<std::string> command; // argv, for the outputs
  double mass = NAN;                // --mass kg; NaN: --density x the occupied volume
  double density = 200;             // --density kg/m^3
  // simulate only (run_simulate.cpp)
  std::string candidates = "best";  // --candidates best|sample:N|FILE
  uint64_t seed = 1;                // --seed
  std::vector<std::string> trial_params;  // --trial-param NAME=VALUE
};

// `graspmap depthmap` (apps/modules/depthmap.cpp, the module
// graspmap_cmd_depthmap.so: command_module.hpp).
struct DepthOptions {
  std::string target = "builtin:satellite";
  std::string reader;
  double leaf = NAN;
  std::string units;                // --units, --scale, --transform: as for plan
  double scale = NAN;
  std::string transform;
  bool from_voxels = false;         // a mesh: cast against its voxels, not its triangles
  std::vector<std::string> plugin_dirs;
  std::string camera = "phoxi";     // preset
  int width = 0, height = 0;        // 0: the preset's
  double fx = NAN, fy = NAN, cx = NAN, cy = NAN;
  std::vector<double> eye, look_at, up{0, 0, 1};
  std::vector<double> pose;         // X Y Z QW QX QY QZ, world-from-camera
  std::string frame;                // default: the preset's name
  std::string out = "graspmap-depth";
  bool quiet = false;
};
int run_depthmap(const DepthOptions& o);

int run_plan(const RunOptions& o);
int run_simulate(const RunOptions& o);  // apps/modules/simulate.cpp, graspmap_cmd_simulate.so
int run_voxelize(const RunOptions& o);
int run_local(const RunOptions& o);
int run_update(const RunOptions& o);
int run_info(const RunOptions& o);
int run_plugins(const std::vector<std::string>& plugin_dirs);
int run_grippers();

}  // namespace graspmap::app

namespace CLI {
class App;
}

namespace graspmap::app {

// `graspmap bench` (run_bench.cpp): registers its options; runs it once parsed.
CLI::App* add_bench_command(CLI::App& app);
int run_bench();

// The first option given to `update` that it does not handle (its name), or
// "" (run_update.cpp): update re-scores only what its influence boxes cover,
// so an option it does not know could change a score it reuses.
std::string unhandled_update_option(const CLI::App& update);

// `graspmap calibrate` (run_calibrate.cpp): the same pattern.
CLI::App* add_calibrate_command(CLI::App& app);
int run_calibrate();

// `graspmap route` (run_route.cpp): the same pattern.
CLI::App* add_route_command(CLI::App& app);
int run_route();

}  // namespace graspmap::app
