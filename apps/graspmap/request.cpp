#include "request.hpp"

#include <cmath>

#include <csignal>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <unistd.h>

#include "graspmap/backends/mpi/ranks.hpp"
#include "graspmap/core/memory_budget.hpp"
#include "graspmap/plan/depths.hpp"
#include "graspmap/io/atomic_file.hpp"
#include "graspmap/plan/request_checks.hpp"
#include "graspmap/plan/error_text.hpp"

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

}  // namespace

const std::atomic<bool>& interrupted() { return g_interrupted; }

std::vector<double> depth_list(const RunOptions& o) {
  if (!o.depths_given) return {};
  const std::string quoted = "--depths '" + o.depths + "'";
  const std::string how = "; give standoffs in metres separated by commas, e.g. --depths 0,0.005,0.01";
  if (o.standoff_given)
    throw std::runtime_error("--standoff and --depths both given: --depths lists every standoff; use --depths " +
                             o.depths + " alone, or --standoff alone");
  if (o.approach_clearance > 0)
    throw std::runtime_error("--approach-clearance and --depths both given: the corridor is checked at one standoff; "
                             "use --standoff with --approach-clearance, or --depths alone");
  std::vector<double> out;
  size_t start = 0;
  for (;;) {
    const size_t end = std::min(o.depths.find(',', start), o.depths.size());
    std::string item = o.depths.substr(start, end - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    const std::string nth = "item " + std::to_string(out.size() + 1);
    if (item.empty()) throw std::runtime_error(quoted + ": " + nth + " is empty" + how);
    char* stop = nullptr;
    const double d = std::strtod(item.c_str(), &stop);
    if (stop != item.c_str() + item.size() || !std::isfinite(d))
      throw std::runtime_error(quoted + ": " + nth + " '" + item + "' is not a finite number of metres" + how);
    out.push_back(d);
    if (end == o.depths.size()) break;
    start = end + 1;
  }
  const std::string problem = depths_problem(out);
  if (!problem.empty()) throw std::runtime_error(quoted + ": " + problem);
  return out;
}

void validate_options(const RunOptions& o) {
  RequestNumbers n;
  n.rolls = o.rolls;
  n.top = o.top;
  n.threads = o.threads;
  n.standoff = o.standoff;
  n.nms_radius = o.nms_radius;
  n.normal_radius = o.normal_radius;
  n.leaf = o.leaf;
  n.roi = o.roi;
  if (!std::isnan(o.mass)) n.mass = o.mass;
  n.density = o.density;
  if (o.at.size() == 3) n.at = Vec3{o.at[0], o.at[1], o.at[2]};
  check_request_numbers(n);
  (void)depth_list(o);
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

GridLayout layout_option(const std::string& name) { return layout_named(name); }

namespace {

// --approach-cone AX AY AZ DEG and --reach X Y Z R, each refused in one line
// when it does not describe a cone or a sphere.
CandidateFilters candidate_filters(const RunOptions& o) {
  CandidateFilters f;
  auto finite = [](const std::vector<double>& v) {
    for (double x : v)
      if (!std::isfinite(x)) return false;
    return true;
  };
  if (!o.approach_cone.empty()) {
    const std::vector<double>& c = o.approach_cone;
    const Vec3 axis{c[0], c[1], c[2]};
    if (!finite(c) || !(norm(axis) > 0) || c[3] < 0 || c[3] > 180)
      throw std::runtime_error("--approach-cone needs a direction AX AY AZ other than 0 0 0 and an angle DEG in "
                               "[0, 180] degrees, all finite");
    f.cone = ApproachCone{axis, c[3]};
  }
  if (!o.reach.empty()) {
    const std::vector<double>& r = o.reach;
    if (!finite(r) || r[3] < 0)
      throw std::runtime_error("--reach needs a finite point X Y Z and a radius R >= 0 in metres");
    f.reach = ReachSphere{{r[0], r[1], r[2]}, r[3]};
  }
  return f;
}

}  // namespace

PlanRequest plan_request(const RunOptions& o, bool score) {
  PlanRequest q;
  q.target = target_sources(o);
  q.gripper = o.gripper;
  q.score = score;
  q.metrics = o.metric;
  q.params = o.params;
  q.rolls = o.rolls;
  q.standoff = o.standoff;
  q.depths = depth_list(o);
  q.top = o.top;
  q.threads = o.threads;
  if (!o.roi.empty()) q.roi = Box{{o.roi[0], o.roi[1], o.roi[2]}, {o.roi[3], o.roi[4], o.roi[5]}};
  if (!o.at.empty()) q.at = Vec3{o.at[0], o.at[1], o.at[2]};
  for (const std::string& f : o.fragile) add_fragile_spec(q.fragile, f);
  q.approach_clearance = o.approach_clearance;
  q.filters = candidate_filters(o);
  q.nms_radius = o.nms_radius;
  q.normal_radius = o.normal_radius;
  q.layout = layout_option(o.layout);
  q.backend = backend_named(o.backend);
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

void start_ranks(const RunOptions& o) {
  const std::string note = ranks_start(o.backend);
  if (!note.empty() && !o.quiet) std::fprintf(stderr, "graspmap: note: %s\n", note.c_str());
}

bool this_rank_reports() { return mpi_active() || launcher_rank() <= 0; }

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
