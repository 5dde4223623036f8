// `graspmap update`: a plan's folder with its state file and a changed
// target in; the full plan's outputs on the new target out, with only the
// candidates a changed voxel can reach scored again (graspmap/plan/update.hpp).
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

#include "graspmap/core/cancel.hpp"
#include "graspmap/plan/update.hpp"
#include "plan_files.hpp"
#include "progress.hpp"
#include "request.hpp"

namespace graspmap::app {

namespace {

// The options whose effect on the candidates update knows: the target and
// how it is read, everything that score_options records, and what only
// shapes the outputs.
const std::set<std::string> kHandled = {
    "--target",   "--reader",   "--leaf",        "--voxels",        "--units",      "--scale",
    "--transform", "--register", "--reader-option", "--layout",     "--max-memory", "--gripper",
    "--metric",   "--param",    "--rolls",       "--standoff",      "--top",        "--threads",
    "--out",      "--roi",      "--nms-radius",  "--normal-radius", "--plugin-dir", "--backend",
    "--quiet",    "--mass",     "--density",     "--formats",       "--calibration", "--state",
    "--from",     "--help",     "--approach-clearance", "--approach-cone", "--reach", "--fragile", "--depths"};

bool is_folder(const std::string& p) {
  struct stat st{};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

}  // namespace

std::string unhandled_update_option(const CLI::App& update) {
  for (const CLI::Option* opt : update.get_options()) {
    if (opt->count() == 0) continue;
    for (const std::string& n : opt->get_lnames())
      if (!kHandled.count("--" + n)) return "--" + n;
  }
  return {};
}

int run_update(const RunOptions& o) {
  if (o.from.empty() || !is_folder(o.from))
    throw std::runtime_error("update: --from '" + o.from +
                             "' is not a folder; give the output folder of a `graspmap plan --state` run");
  PlanRequest request = plan_request(o, true);
  check_state_request(request);
  request.keep_depth_scores = o.state;
  if (request.backend == PlanBackend::Mpi)
    throw std::runtime_error("--backend mpi is for plan: update runs in one process; use --backend cpu");
  const std::string path = o.from + "/" + io::kRunStateFile;
  io::OpenedRunState old = io::open_run_state(path);
  start_run(o);
  std::optional<Calibration> cal;
  if (!o.calibration.empty()) cal = read_calibration(o.calibration);
  CommandObserver observer(o.quiet);
  PlanHooks hooks = command_hooks(observer);
  const PlanRequest q = request;
  UpdateResult u;
  try {
    u = run_update(std::move(request), std::move(old), std::move(hooks));
  } catch (const UpdateRefused& e) {
    throw std::runtime_error("update: " + path + ": " + e.what());
  }
  if (interrupted()) throw Interrupted();
  const std::vector<const CalibrationCurve*> curves = calibration_curves(cal, o, *u.plan.prepared);
  std::optional<io::RunState> state;
  if (o.state) state = run_state_of(u.plan, q);
  const uint64_t total = u.plan.sweep.voxels.size();
  char note[256];
  std::snprintf(note, sizeof note, "update   %llu voxels changed; %llu of %llu candidate voxels scored again (%.2f%%)",
                (unsigned long long)u.changed_voxels, (unsigned long long)u.rescored, (unsigned long long)total,
                total ? 100.0 * double(u.rescored) / double(total) : 0.0);
  const std::string line = u.rescored_why.empty() ? std::string(note) : std::string(note) + ": " + u.rescored_why;
  return write_plan_outputs(u.plan, q, o, curves, state ? &*state : nullptr, line);
}

}  // namespace graspmap::app
