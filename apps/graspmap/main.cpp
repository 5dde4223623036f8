// The graspmap command: parses, wires, prints. No scoring logic lives here.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <new>

#include "options.hpp"

using namespace graspmap::app;

namespace {

void add_run_options(CLI::App* c, RunOptions& o) {
  c->add_option("--target", o.target, "octree/mesh/cloud file or builtin:NAME")->capture_default_str();
  c->add_option("--reader", o.reader, "reader plugin (default: by prefix or extension)");
  c->add_option("--leaf", o.leaf, "leaf size in metres, for readers that voxelise (builtin: 0.01)");
  c->add_option("--gripper", o.gripper, "preset (simple, robotiq-2f85, yumi) or JSON file")->capture_default_str();
  c->add_option("--metric", o.metric, "metric name or number, or a list: 1,5,7")->capture_default_str();
  c->add_option("--param", o.params, "metric parameter NAME=VALUE (repeatable)");
  c->add_option("--rolls", o.rolls, "rolls per voxel, 1..255")->capture_default_str();
  c->add_option("--standoff", o.standoff, "metres the gripper backs away from the surface")->capture_default_str();
  c->add_option("--top", o.top, "best grasps to report")->capture_default_str();
  c->add_option("--threads", o.threads, "worker threads (0 = all cores)")->capture_default_str();
  c->add_option("--out", o.out, "output folder")->capture_default_str();
  c->add_option("--roi", o.roi, "candidates only inside XMIN YMIN ZMIN XMAX YMAX ZMAX (metres)")->expected(6);
  c->add_option("--nms-radius", o.nms_radius, "best-grasp suppression radius in metres (default W/2)");
  c->add_option("--normal-radius", o.normal_radius, "normal estimator neighbourhood in voxels")->capture_default_str();
  c->add_option("--plugin-dir", o.plugin_dirs, "extra plugin folder, searched first (repeatable)");
  c->add_option("--backend", o.backend, "cpu (row spans on the dense grid) or reference (plain octree walk)")
      ->check(CLI::IsMember({"cpu", "reference"}))
      ->capture_default_str();
  c->add_flag("--quiet", o.quiet, "no progress bar and no summary");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"graspmap: global graspability maps of voxelised targets"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("graspmap ") + GRASPMAP_VERSION);
  RunOptions plan_o, local_o, info_o;
  std::vector<std::string> plugin_dirs;
  auto* plan = app.add_subcommand("plan", "map every surface voxel and roll, write the best grasps");
  add_run_options(plan, plan_o);
  auto* local = app.add_subcommand("local", "score every roll of the voxel at one point");
  add_run_options(local, local_o);
  local->add_option("--at", local_o.at, "X Y Z of the point (metres)")->expected(3)->required();
  auto* plugins = app.add_subcommand("plugins", "list the metric and reader plugins found, and where");
  plugins->add_option("--plugin-dir", plugin_dirs, "extra plugin folder, searched first (repeatable)");
  auto* grippers = app.add_subcommand("grippers", "list the gripper presets and their dimensions");
  auto* info = app.add_subcommand("info", "resolution, voxel counts, bounding box, memory of a plan");
  info->add_option("target", info_o.target, "octree/mesh/cloud file or builtin:NAME")->required();
  info->add_option("--reader", info_o.reader, "reader plugin");
  info->add_option("--leaf", info_o.leaf, "leaf size in metres, for readers that voxelise");
  info->add_option("--gripper", info_o.gripper, "gripper whose margin and guard apply")->capture_default_str();
  info->add_option("--rolls", info_o.rolls, "rolls per voxel for the memory estimate")->capture_default_str();
  info->add_option("--plugin-dir", info_o.plugin_dirs, "extra plugin folder (repeatable)");
  info->add_flag("--quiet", info_o.quiet, "no warnings");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // a malformed command line (outputs.md)
  }
  std::vector<std::string> cmd(argv, argv + argc);
  cmd[0] = "graspmap";
  try {
    if (*plan) return plan_o.command = cmd, run_plan(plan_o);
    if (*local) return local_o.command = cmd, run_local(local_o);
    if (*plugins) return run_plugins(plugin_dirs);
    if (*grippers) return run_grippers();
    if (*info) return info_o.command = cmd, run_info(info_o);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "graspmap: error: out of memory; use a coarser leaf size or a region of interest\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "graspmap: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
