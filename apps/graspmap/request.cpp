#include <cmath>
#include "request.hpp"

#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <unistd.h>

#include "graspmap/backends/mpi/ranks.hpp"
#include "graspmap/core/memory_budget.hpp"
#include "graspmap/io/atomic_file.hpp"
#include "error_text.hpp"

namespace graspmap::app {

namespace {
std::atomic<bool> g_interrupted{false};
// The first signal asks every phase to stop at its next check (exit 3 once
// it has); a second one, for a phase that cannot be interrupted (a reader
// plugin at work), removes the pending temporaries and leaves at once.
// Both paths use only async-signal-safe calls.
extern "C" void on_signal(int) {
  if (g_interrupted.exchange(true)) {
    io::remove_pending_temporaries();
    static const char msg[] = "graspmap: interrupted again; stopped at once, no output was written\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(3);
  }
}

void print_plugin_note(const PluginNote& n) {
  std::fprintf(stderr, "graspmap: warning: plugin %s: %s\n", n.path.c_str(), n.message.c_str());
}
}  // namespace

const std::atomic<bool>& interrupted() { return g_interrupted; }

void report_plugin_notes(const PluginRegistry& reg, bool quiet) {
  if (quiet) return;
  for (const PluginNote& n : reg.notes()) print_plugin_note(n);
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

void start_run(const RunOptions& o) {
  validate_options(o);
  set_memory_budget(o.max_memory, "--max-memory");  // every guard of the run checks against it
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

TargetSources target_sources(const RunOptions& o) {
  TargetSources t;
  t.sources = o.targets.empty() ? std::vector<std::string>{o.target} : o.targets;
  t.reader = o.reader;
  t.leaf = o.leaf;
  t.voxels = o.voxels;
  t.units = o.units;
  t.scale = o.scale;
  t.transform = o.transform;
  t.register_views = o.register_views;
  t.options = o.reader_options;
  return t;
}

GridLayout layout_option(const std::string& name) {
  const std::optional<GridLayout> layout = layout_from_name(name);
  if (!layout) throw std::runtime_error("--layout '" + name + "' is not one of auto, dense, sparse");
  return *layout;
}

PlanRequest plan_request(const RunOptions& o, bool score) {
  PlanRequest q;
  q.target = target_sources(o);
  q.gripper = o.gripper;
  q.score = score;
  q.metrics = o.metric;
  q.params = o.params;
  q.rolls = o.rolls;
  q.standoff = o.standoff;
  q.top = o.top;
  q.threads = o.threads;
  if (!o.roi.empty()) q.roi = Box{{o.roi[0], o.roi[1], o.roi[2]}, {o.roi[3], o.roi[4], o.roi[5]}};
  if (!o.at.empty()) q.at = Vec3{o.at[0], o.at[1], o.at[2]};
  for (const std::string& f : o.fragile) add_fragile_spec(q.fragile, f);
  q.nms_radius = o.nms_radius;
  q.normal_radius = o.normal_radius;
  q.layout = layout_option(o.layout);
  const std::optional<PlanBackend> backend = plan_backend_from_name(o.backend);
  if (!backend) throw std::runtime_error("--backend '" + o.backend + "' is not one of cpu, reference, cuda, mpi");
  q.backend = *backend;
  q.plugin_dirs = o.plugin_dirs;
  q.output_folder = o.out;
  if (!std::isnan(o.mass)) q.mass = o.mass;
  q.density = o.density;
  return q;
}

void CommandObserver::plugin_refused(const PluginNote& n) {
  if (!quiet_) print_plugin_note(n);
}

void CommandObserver::default_leaf_chosen(const std::string& why) {
  if (!quiet_) std::printf("leaf     %s; give --leaf or --voxels to choose\n", why.c_str());
}

void CommandObserver::resolution_warning(const std::string& text) {
  if (!quiet_) std::fprintf(stderr, "graspmap: warning: %s\n", text.c_str());
}

void CommandObserver::fragile_pattern_unmatched(const std::string& pattern, const std::vector<std::string>& labels) {
  if (quiet_) return;
  std::string found;
  for (const std::string& l : labels) found += (found.empty() ? "" : ", ") + l;
  std::fprintf(stderr, "graspmap: warning: --fragile pattern '%s' matches no material; %s\n", pattern.c_str(),
               labels.empty() ? "the target has no materials" : ("the materials found: " + found).c_str());
}

void CommandObserver::fragile_box_empty(const std::string& box) {
  if (!quiet_)
    std::fprintf(stderr, "graspmap: warning: --fragile %s holds no voxel of the target; it marks nothing\n",
                 box.c_str());
}

void CommandObserver::layout_planned(const LayoutPlan& plan) {
  if (!quiet_)
    std::printf("grid     %lld x %lld x %lld voxels, layout %s\n", (long long)plan.shape.nx, (long long)plan.shape.ny,
                (long long)plan.shape.nz, describe_layout(plan).c_str());
}

PlanHooks command_hooks(CommandObserver& observer) {
  PlanHooks h;
  h.observer = &observer;
  h.cancel = &g_interrupted;
  return h;
}

int on_every_rank(const std::function<void()>& phase) {
  const PhaseOutcome out = on_all_ranks(phase, error_line);
  if (out.status < 0) return out.status;
  io::remove_pending_temporaries();
  if (mpi_root()) {
    if (out.status == 3)
      std::fprintf(stderr, "graspmap: interrupted; no output was written\n");
    else
      std::fprintf(stderr, "graspmap: error: %s\n", out.error.c_str());
  }
  return out.status;
}

}  // namespace graspmap::app
