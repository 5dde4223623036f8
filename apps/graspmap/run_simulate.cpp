// `graspmap simulate`: capture trials of a plan's candidates in MuJoCo
// (graspmap/plan/simulate.hpp), then trials.json, trials.csv, summary.json
// and calibration.png, all or none.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/cancel.hpp"
#include "graspmap/core/text.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "request.hpp"

#ifdef GRASPMAP_HAVE_MUJOCO
#include "graspmap/plan/simulate.hpp"
#include "graspmap/plan/trial_outputs.hpp"
#endif

namespace graspmap::app {

#ifndef GRASPMAP_HAVE_MUJOCO

int run_simulate(const RunOptions&) {
  throw std::runtime_error("simulate: this graspmap was built without MuJoCo (install libmujoco-dev, then rebuild)");
}

#else

namespace {

SimulateRequest simulate_request(const RunOptions& o) {
  if (o.backend == "mpi")
    throw std::runtime_error("--backend mpi is for plan: simulate runs its trials in one process; use --backend cpu");
  if (o.depths_given)
    throw std::runtime_error("--depths is for plan and local: a capture trial tests one pose under every metric, "
                             "whose best depths differ; give simulate one --standoff");
  return simulate_request_of(plan_request(o, true), o.trial_params, o.candidates, o.seed);
}

void print_summary(const SimulateResult& s) {
  const PreparedPlan& job = *s.plan.prepared;
  size_t successes = 0;
  for (const SimulatedTrial& t : s.trials) successes += t.result.success;
  std::printf("target   %s (reader %s), leaf %s m, mass %s kg\n", job.target.source.c_str(),
              job.target.reader.c_str(), number_text(job.target.leaf).c_str(), number_text(job.mass.mass).c_str());
  std::printf("trials   %zu on %d threads in %.3f s: %.2f trials/s (%.2f per thread); %zu succeeded\n",
              s.trials.size(), s.threads, s.seconds, s.seconds > 0 ? double(s.trials.size()) / s.seconds : 0.0,
              s.seconds > 0 ? double(s.trials.size()) / s.seconds / s.threads : 0.0, successes);
}

}  // namespace

int run_simulate(const RunOptions& o) {
  start_run(o);
  CommandObserver observer(o.quiet);
  SimulateRequest request = simulate_request(o);
  std::optional<ProgressBar> sweep_bar, trial_bar;
  SimulateHooks hooks;
  hooks.plan = command_hooks(observer);
  hooks.plan.progress = [&](uint64_t done, uint64_t total) {
    if (!sweep_bar) sweep_bar.emplace(!o.quiet && isatty(2));
    sweep_bar->update(done, total);
  };
  hooks.trial_progress = [&](size_t done, size_t total) {
    if (!trial_bar) trial_bar.emplace(!o.quiet && isatty(2), "trials");
    trial_bar->update(done, total);
  };
  const SimulateResult result = run_simulate_request(std::move(request), std::move(hooks));
  if (interrupted()) throw Interrupted();
  TrialsRun run;
  run.version = GRASPMAP_VERSION;
  run.command = o.command;
  run.top = o.top;
  const std::vector<std::string> paths = write_trial_outputs(result, run, o.out, &interrupted());
  if (!o.quiet) {
    print_summary(result);
    std::printf("\nwrote\n");
    for (const std::string& p : paths) std::printf("  %s\n", p.c_str());
  }
  return 0;
}

#endif

}  // namespace graspmap::app
