// The graspmap command: parses, wires, prints. No scoring logic lives here.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "graspmap/backends/mpi/ranks.hpp"
#include "backends/cuda/cuda_backend.hpp"
#include "cli_values.hpp"
#include "command_errors.hpp"
#include "command_module.hpp"
#include "depth_presets.hpp"
#include "huge_page_heap.hpp"
#include "options.hpp"
#include "request.hpp"
#include "targets.hpp"

using namespace graspmap::app;
using graspmap::launcher_rank;

namespace {

// `simulate` runs in its command module (command_module.hpp), built with MuJoCo only.
int simulate_command(const RunOptions& o) {
#ifdef GRASPMAP_HAVE_MUJOCO
  return run_command_module("simulate", &o);
#else
  (void)o;
  throw std::runtime_error("simulate: this graspmap was built without MuJoCo (install libmujoco-dev, then rebuild)");
#endif
}

// What plan, local and info say of their --reader, --leaf and --gripper.
struct TargetHelp {
  const char* reader;
  const char* leaf;
  const char* gripper;
};

// The reader and layout flags, --reader, --leaf and --gripper.
void add_target_options(CLI::App* c, RunOptions& o, const TargetHelp& help) {
  add_reader_flags(c, o);
  add_layout_flags(c, o.layout, o.max_memory);
  c->add_option("--reader", o.reader, help.reader);
  c->add_option("--leaf", o.leaf, help.leaf)->transform(real_number(graspmap::request_limits::leaf));
  c->add_option("--gripper", o.gripper, help.gripper)->capture_default_str();
}

// --mass and --density: the target's mass (mass_properties.hpp).
void add_mass_options(CLI::App* c, RunOptions& o) {
  c->add_option("--mass", o.mass, "target mass in kg (default: --density x the occupied volume)")
      ->transform(real_number(graspmap::request_limits::mass));
  c->add_option("--density", o.density, "target density in kg/m^3")
      ->transform(real_number(graspmap::request_limits::density))
      ->capture_default_str();
}

// The candidate filters of plan and update.
void add_filter_options(CLI::App* c, RunOptions& o) {
  c->add_option("--approach-cone", o.approach_cone,
                "AX AY AZ DEG: only candidates whose approach lies within DEG degrees of the direction")
      ->expected(4);
  c->add_option("--reach", o.reach, "X Y Z R: only candidates whose origin lies within R m of the point")
      ->expected(4);
}

void add_run_options(CLI::App* c, RunOptions& o) {
  c->add_option("--target", o.targets,
                 "octree/mesh/cloud file or builtin:NAME (default builtin:satellite); repeat to merge views");
  add_target_options(c, o,
                     {"reader plugin (default: by prefix or extension)",
                      "leaf size in metres, for readers that voxelise (builtin: 0.01)",
                      "preset (simple, robotiq-2f85, yumi) or JSON file"});
  c->add_option("--metric", o.metric, "metric name or number, or a list: 1,5,7")->capture_default_str();
  c->add_option("--param", o.params, "metric parameter NAME=VALUE (repeatable)");
  c->add_option("--rolls", o.rolls, "rolls per voxel, 1..255")->transform(whole_number(graspmap::request_limits::rolls))->capture_default_str();
  c->add_option("--standoff", o.standoff, "metres the gripper backs away from the surface")
      ->transform(real_number(graspmap::request_limits::standoff))
      ->each([&o](const std::string&) { o.standoff_given = true; })
      ->capture_default_str();
  c->add_option_function<std::string>(
      "--depths",
      [&o](const std::string& v) {
        o.depths = v;
        o.depths_given = true;
      },
      "standoffs in metres, comma separated (negative = deeper): every candidate is scored at each, the best kept");
  c->add_option("--top", o.top, "best grasps to report")->transform(whole_number(graspmap::request_limits::top))->capture_default_str();
  c->add_option("--threads", o.threads, "worker threads (0 = all cores)")
      ->transform(whole_number(graspmap::request_limits::threads))
      ->capture_default_str();
  c->add_option("--out", o.out, "output folder")->capture_default_str();
  c->add_option("--roi", o.roi, "candidates only inside XMIN YMIN ZMIN XMAX YMAX ZMAX (metres)")->expected(6);
  c->add_option("--fragile", o.fragile,
                "zones no grasp may touch: material patterns 'foil_*,dish_*', a label CSV (i,j,k[,...]) or "
                "box:X0,Y0,Z0,X1,Y1,Z1 (metres); repeatable");
  c->add_option("--approach-clearance", o.approach_clearance,
                "metres every body box must sweep back along -approach through free voxels (0: off)")
      ->transform(real_number("--approach-clearance", Sign::NonNegative, "metres"))
      ->capture_default_str();
  c->add_option("--nms-radius", o.nms_radius, "best-grasp suppression radius in metres (default W/2)")
      ->transform(real_number(graspmap::request_limits::nms_radius));
  c->add_option("--normal-radius", o.normal_radius, "normal estimator neighbourhood in voxels")
      ->transform(whole_number(graspmap::request_limits::normal_radius))
      ->capture_default_str();
  c->add_option("--plugin-dir", o.plugin_dirs, "extra plugin folder, searched first (repeatable)");
  c->add_option("--backend", o.backend,
                 "cpu (row spans on the grid), reference (plain octree walk), cuda (surface, probes and "
                 "metric formulas on the GPU) or mpi (under mpirun: plan's surface voxels, simulate's trials "
                 "split across ranks)")
      ->transform(one_of("--backend", graspmap::backend_choices()))
      ->capture_default_str();
  c->add_flag("--quiet", o.quiet, "no progress bar and no summary");
}

}  // namespace

int main(int argc, char** argv) {
  graspmap::app::keep_heap_in_huge_pages();
  CLI::App app{"graspmap: global graspability maps of voxelised targets"};
  app.require_subcommand(1);
  // The version and what this build can run (--backend).
  app.set_version_flag("--version", std::string("graspmap ") + GRASPMAP_VERSION + "\nbackends: cpu, reference" +
#ifdef GRASPMAP_HAVE_MPI
                                        ", mpi" +
#else
                                        ", mpi (one rank: built without MPI)" +
#endif
                                        (graspmap::cuda_built() ? ", cuda (architectures " GRASPMAP_CUDA_ARCHS ")"
                                                      : ", cuda (not built: no nvcc at configure time)"));
  RunOptions plan_o, local_o, info_o, sim_o;
  std::vector<std::string> plugin_dirs;
  auto* plan = app.add_subcommand("plan", "map every surface voxel and roll, write the best grasps");
  add_run_options(plan, plan_o);
  add_mass_options(plan, plan_o);
  plan->add_option("--formats", plan_o.formats,
                   "output formats, comma separated: ply,ot,json,csv,png,html (default: every exporter found)");
  plan->add_option("--calibration", plan_o.calibration,
                   "cal.json of `graspmap calibrate`: adds p_success (of the best roll's score) to the outputs");
  add_filter_options(plan, plan_o);
  plan->add_flag("--state", plan_o.state, "also write state.gmstate, what `graspmap update` starts from");
  RunOptions update_o;  // `graspmap update` (run_update.cpp)
  auto* update = app.add_subcommand("update", "a plan's map for a changed target, scoring only what the change reaches");
  add_run_options(update, update_o);
  add_mass_options(update, update_o);
  update->add_option("--from", update_o.from, "output folder of a `plan --state` run (its state.gmstate)")->required();
  add_filter_options(update, update_o);
  update->add_option("--formats", update_o.formats, "output formats, as for plan");
  update->add_option("--calibration", update_o.calibration, "cal.json, as for plan");
  update->add_flag("--state", update_o.state, "also write state.gmstate for the next update");
  auto* local = app.add_subcommand("local", "score every roll of the voxel at one point");
  add_run_options(local, local_o);
  local->add_option("--at", local_o.at, "X Y Z of the point (metres)")->expected(3)->required();
  auto* simulate = app.add_subcommand("simulate", "capture trials in MuJoCo: how well each score predicts success");
  add_run_options(simulate, sim_o);
  add_mass_options(simulate, sim_o);
  simulate->add_option("--candidates", sim_o.candidates, "best, sample:N or a file (grasps.json, or CSV rows i,j,k,roll)")
      ->capture_default_str();
  simulate->add_option("--seed", sim_o.seed, "seed of sample:N")->capture_default_str();
  simulate->add_option("--trial-param", sim_o.trial_params, "trial protocol parameter NAME=VALUE (repeatable)");
  auto* plugins = app.add_subcommand("plugins", "list the metric, reader and exporter plugins found, and where");
  plugins->add_option("--plugin-dir", plugin_dirs, "extra plugin folder, searched first (repeatable)");
  auto* grippers = app.add_subcommand("grippers", "list the gripper presets and their dimensions");
  auto* info = app.add_subcommand("info", "resolution, voxel counts, bounding box, memory of a plan");
  info->add_option("target", info_o.targets, "octree/mesh/cloud file(s) or builtin:NAME")->required();
  add_target_options(info, info_o,
                     {"reader plugin", "leaf size in metres, for readers that voxelise",
                      "gripper whose margin and guard apply"});
  info->add_option("--rolls", info_o.rolls, "rolls per voxel for the memory estimate")
      ->transform(whole_number("--rolls", 1, 255))
      ->capture_default_str();
  info->add_option("--plugin-dir", info_o.plugin_dirs, "extra plugin folder (repeatable)");
  info->add_flag("--quiet", info_o.quiet, "no warnings");
  add_mass_options(info, info_o);
  auto* bench = add_bench_command(app);
  auto* calibrate = add_calibrate_command(app);
  auto* route = add_route_command(app);
  RunOptions vox_o;  // `graspmap voxelize` (run_voxelize.cpp)
  auto* vox = app.add_subcommand("voxelize", "mesh or point cloud in, OctoMap .bt out (binvox + binvox2bt in one)");
  vox->add_option("input", vox_o.targets, "mesh or cloud file(s); several are merged")->required();
  vox->add_option("--reader", vox_o.reader, "reader plugin (default: by extension)");
  vox->add_option("--leaf", vox_o.leaf, "leaf size in metres")->transform(real_number("--leaf", Sign::Positive, "metres"));
  add_reader_flags(vox, vox_o);
  vox->add_option("-o,--output", vox_o.output, "the .bt file to write")->required();
  vox->add_option("--plugin-dir", vox_o.plugin_dirs, "extra plugin folder (repeatable)");
  vox->add_flag("--quiet", vox_o.quiet, "no summary");

  DepthOptions depth_o;
  auto* depth = app.add_subcommand("depthmap", "depth images (.npy, 16-bit .png, mask, GQ-CNN .intr) of a target");
  depth->add_option("--target", depth_o.target, "octree/mesh/cloud file, a map.ot, or builtin:NAME")->capture_default_str();
  depth->add_option("--reader", depth_o.reader, "reader plugin (default: by prefix or extension)");
  depth->add_option("--leaf", depth_o.leaf, "leaf size in metres, for readers that voxelise")
      ->transform(real_number("--leaf", Sign::Positive, "metres"));
  depth->add_option("--units", depth_o.units, "file units of a mesh or cloud: m (default), cm, mm, um, km, in, ft");
  depth->add_option("--scale", depth_o.scale, "scale applied after the units")->transform(real_number("--scale", Sign::Positive));
  depth->add_option("--transform", depth_o.transform, "3 numbers (translation) or 12/16 (row-major 3x4/4x4)");
  depth->add_flag("--from-voxels", depth_o.from_voxels,
                  "a mesh: cast against its voxels at --leaf instead of its triangles");
  depth->add_option("--camera", depth_o.camera, "camera preset: " + depth_presets_help())->capture_default_str();
  depth->add_option("--width", depth_o.width, "image width in pixels (overrides the preset)");
  depth->add_option("--height", depth_o.height, "image height in pixels (overrides the preset)");
  depth->add_option("--fx", depth_o.fx, "focal length in pixels along x")->transform(real_number("--fx", Sign::Positive, "pixels"));
  depth->add_option("--fy", depth_o.fy, "focal length in pixels along y")->transform(real_number("--fy", Sign::Positive, "pixels"));
  depth->add_option("--cx", depth_o.cx, "principal point x (pixel centres are integers)")
      ->transform(real_number("--cx", Sign::Any, "pixels"));
  depth->add_option("--cy", depth_o.cy, "principal point y")->transform(real_number("--cy", Sign::Any, "pixels"));
  depth->add_option("--eye", depth_o.eye, "camera position X Y Z (metres)")->expected(3);
  depth->add_option("--look-at", depth_o.look_at, "point on the optical axis X Y Z (metres)")->expected(3);
  depth->add_option("--up", depth_o.up, "world direction that is up in the image (default 0 0 1)")->expected(3);
  depth->add_option("--pose", depth_o.pose, "camera pose X Y Z QW QX QY QZ (world from OpenCV camera frame)")->expected(7);
  depth->add_option("--frame", depth_o.frame, "frame name written into camera.intr (default: the preset's)");
  depth->add_option("--plugin-dir", depth_o.plugin_dirs, "extra plugin folder, searched first (repeatable)");
  depth->add_option("--out", depth_o.out, "output folder")->capture_default_str();
  depth->add_flag("--quiet", depth_o.quiet, "no summary");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (launcher_rank() <= 0) app.exit(e);  // under mpirun: rank 0 says it once
    return 2;  // a malformed command line (outputs.md)
  }
  // A value spelled well but out of range (cli_values.hpp): a refused
  // request, once the command line as a whole parsed.
  if (!range_error().empty()) {
    if (launcher_rank() <= 0) std::fprintf(stderr, "graspmap: error: %s\n", range_error().c_str());
    return 1;
  }
  std::vector<std::string> cmd(argv, argv + argc);
  cmd[0] = "graspmap";
  // MPI (--backend mpi, ranks.hpp) is finalised on every way out of main.
  struct RanksGuard {
    ~RanksGuard() { graspmap::ranks_stop(); }
  } ranks_guard;
  // A refusal before MPI runs happens alike on every rank a launcher started:
  // rank 0 alone prints it.
  return run_reporting_failures([&]() -> int {
    if (*plan) start_ranks(plan_o);
    if (*local && local_o.backend != "mpi") start_ranks(local_o);
    if (*update && update_o.backend != "mpi") start_ranks(update_o);
    for (RunOptions* ro : {&plan_o, &local_o, &info_o, &vox_o, &sim_o, &update_o})  // several --target: shown joined by ';'
      if (!ro->targets.empty()) {
        ro->target.clear();
        for (const std::string& t : ro->targets) ro->target += (ro->target.empty() ? "" : ";") + t;
      }
    if (*vox) return vox_o.command = cmd, run_voxelize(vox_o);
    if (*plan) return plan_o.command = cmd, run_plan(plan_o);
    if (*local) return local_o.command = cmd, run_local(local_o);
    if (*update) {
      if (const std::string opt = unhandled_update_option(*update); !opt.empty())
        throw std::runtime_error("update does not handle " + opt + " yet: run a full `graspmap plan`");
      return update_o.command = cmd, run_update(update_o);
    }
    if (*simulate) return sim_o.command = cmd, simulate_command(sim_o);
    if (*plugins) return run_plugins(plugin_dirs);
    if (*grippers) return run_grippers();
    if (*info) return info_o.command = cmd, run_info(info_o);
    if (*bench) return run_bench();
    if (*calibrate) return run_calibrate();
    if (*route) return run_route();
    if (*depth) return run_command_module("depthmap", &depth_o);
    return 2;
  }, this_rank_reports);
}
