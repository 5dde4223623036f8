#include "job.hpp"

#include <atomic>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <sstream>
#include <unistd.h>
#include <stdexcept>

#include "graspmap/core/cancel.hpp"
#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/gripper_file.hpp"
#include "graspmap/io/sha256.hpp"
#include "graspmap/probes.hpp"
#include "targets.hpp"

namespace graspmap::app {

using namespace graspmap::io;

namespace {
std::atomic<bool> g_interrupted{false};
// The first signal asks every phase to stop at its next check (exit 3 once
// it has); a second one, for a phase that cannot be interrupted (a reader
// plugin at work), removes the pending temporaries and leaves at once.
// Both paths use only async-signal-safe calls.
extern "C" void on_signal(int) {
  if (g_interrupted.exchange(true)) {
    remove_pending_temporaries();
    static const char msg[] = "graspmap: interrupted again; stopped at once, no output was written\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(3);
  }
}
}  // namespace

const std::atomic<bool>& interrupted() { return g_interrupted; }

// An allocation the guards did not foresee failed: --max-memory set to what
// the machine can give makes them refuse up front instead.
const char* out_of_memory_line() {
  return "out of memory; set --max-memory to the memory this machine can give (the guards then refuse up front), "
         "or use a coarser leaf size or a region of interest";
}

std::string fmt(double v, int precision) {
  std::ostringstream o;
  o.precision(precision);
  o << v;
  return o.str();
}

std::string exact(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest form that reads back exactly
  return std::string(buf, r.ptr);
}

void report_plugin_notes(const PluginRegistry& reg, bool quiet) {
  if (quiet) return;
  for (const PluginNote& n : reg.notes())
    std::fprintf(stderr, "graspmap: warning: plugin %s: %s\n", n.path.c_str(), n.message.c_str());
}

void validate_options(const RunOptions& o) {
  if (o.rolls < 1 || o.rolls > 255) throw std::runtime_error("--rolls " + std::to_string(o.rolls) + " is out of range: use 1 to 255");
  if (o.top < 1) throw std::runtime_error("--top must be at least 1");
  if (o.threads < 0) throw std::runtime_error("--threads must be >= 0 (0 = all cores)");
  if (!std::isfinite(o.standoff)) throw std::runtime_error("--standoff must be a finite number of metres");
  if (!std::isnan(o.nms_radius) && !(o.nms_radius >= 0 && std::isfinite(o.nms_radius)))
    throw std::runtime_error("--nms-radius must be a finite number >= 0 (metres)");
  if (o.normal_radius < 2 || o.normal_radius > 8) throw std::runtime_error("--normal-radius must be 2 to 8 voxels");
  if (!std::isnan(o.leaf) && !(o.leaf > 0 && std::isfinite(o.leaf))) throw std::runtime_error("--leaf must be a finite number > 0 (metres)");
  if (!o.roi.empty()) {
    for (double v : o.roi)
      if (!std::isfinite(v)) throw std::runtime_error("--roi values must be finite");
    if (o.roi[0] > o.roi[3] || o.roi[1] > o.roi[4] || o.roi[2] > o.roi[5])
      throw std::runtime_error("--roi XMIN YMIN ZMIN XMAX YMAX ZMAX needs each min <= max");
  }
}

std::unique_ptr<Job> prepare_job(const RunOptions& o, bool with_metrics) {
  validate_options(o);
  set_memory_budget(o.max_memory);  // every guard of the run checks against it
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  auto job = std::make_unique<Job>();
  job->plugins.discover(o.plugin_dirs);
  report_plugin_notes(job->plugins, o.quiet);
  if (with_metrics) job->metrics = select_metrics(job->plugins, o.metric, o.params);

  auto t0 = std::chrono::steady_clock::now();
  // Several --target views, reader flags and the default leaf rule: targets.cpp.
  Gripper provisional = resolve_gripper(o.gripper, std::isnan(o.leaf) ? 0.001 : o.leaf);
  LoadedTargets loaded = load_targets(job->plugins, o, &provisional);
  std::string reader = loaded.reader;
  VoxelSet set = std::move(loaded.set);
  throw_if_cancelled(&g_interrupted);
  double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  job->input_sha256 = loaded.sha256;

  job->gripper = resolve_gripper(o.gripper, set.leaf, &job->gripper_model);
  for (const std::string& w : check_resolution(set.leaf, job->gripper))
    if (!o.quiet) std::fprintf(stderr, "graspmap: warning: %s\n", w.c_str());
  // 32-bit probe counts, from the boxes and the leaf: refused before the
  // grid is planned, let alone built.
  if (with_metrics) check_probe_counts(job->gripper, set.leaf, metric_needs(job->metrics));
  // The layout, against the budget, before anything is allocated: a refusal
  // (neither fits) leaves no output.
  LayoutPlan plan = plan_layout(set, grid_margin(job->gripper, set.leaf, o.standoff), parse_layout(o.layout),
                                memory_budget_bytes());
  if (!o.quiet)
    std::printf("grid     %lld x %lld x %lld voxels, layout %s\n", (long long)plan.shape.nx, (long long)plan.shape.ny,
                (long long)plan.shape.nz, describe_layout(plan).c_str());
  NormalParams np;
  np.radius = o.normal_radius;
  np.cancel = &g_interrupted;
  job->target = prepare_target(std::move(set), std::move(plan), np, o.threads, o.backend == "cuda");
  job->target.source = loaded.source;
  job->target.reader = reader;
  job->target.seconds_load = load_s;
  return job;
}

}  // namespace graspmap::app
