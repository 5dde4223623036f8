// `graspmap simulate`: capture trials of a plan's candidates in MuJoCo
// (graspmap/plan/simulate.hpp), then trials.json, trials.csv, summary.json
// and calibration.png, all or none. Built as the module
// graspmap_cmd_simulate.so (../graspmap/command_module.hpp), so that only this
// command loads MuJoCo; it starts and finalises MPI in its own copy of the
// ranks (graspmap/backends/mpi/ranks.hpp), and its SIGINT handler sets its own
// interrupt flag (request.hpp's start_run), which its phases poll.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/backends/mpi/ranks.hpp"
#include "graspmap/core/cancel.hpp"
#include "graspmap/core/text.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "request.hpp"

#include "graspmap/plan/simulate.hpp"
#include "graspmap/plan/trial_outputs.hpp"
#include "command_errors.hpp"
#include "command_module.hpp"

namespace graspmap::app {

namespace {

SimulateRequest simulate_request(const RunOptions& o) {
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
  std::printf("trials   %zu on %d threads%s in %.3f s: %.2f trials/s (%.2f per thread); %zu succeeded\n",
              s.trials.size(), s.threads,
              mpi_size() > 1 ? (" of " + std::to_string(mpi_size()) + " ranks (MPI)").c_str() : "", s.seconds,
              s.seconds > 0 ? double(s.trials.size()) / s.seconds : 0.0,
              s.seconds > 0 ? double(s.trials.size()) / s.seconds / s.threads : 0.0, successes);
}

// --backend mpi: rank 0 receives every rank's block of trial results in
// trial order, and counts the threads of all ranks and the slowest block
// with the gather as the trials' time. Without MPI, nothing to do.
void gather_trials(SimulateResult& s) {
  if (!mpi_active()) return;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<sim::TrialResult> mine;
  for (size_t i = s.block_begin; i < s.block_end; ++i) mine.push_back(s.trials[i].result);
  const std::vector<sim::TrialResult> all = gather_block_items(mine, s.trials.size());
  s.threads = sum_on_root(s.threads);
  s.seconds = max_on_root(s.seconds) + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!mpi_root()) return;
  for (size_t i = 0; i < all.size(); ++i) s.trials[i].result = all[i];
  s.block_begin = 0;
  s.block_end = all.size();
}

}  // namespace

int run_simulate(const RunOptions& o) {
  // --backend mpi (ranks.hpp): every rank prepares the plan and chooses the
  // same trials, then runs its block of them; an error or interrupt on any
  // rank ends all of them, reported once by rank 0, which alone gathers and
  // writes. Without MPI the phase just runs.
  RunOptions ro = o;
  if (!mpi_root()) ro.quiet = true;  // only rank 0 prints
  CommandObserver observer(ro.quiet);
  std::optional<ProgressBar> sweep_bar, trial_bar;
  std::optional<SimulateResult> simulated;
  const int status = on_every_rank([&] {
    start_run(ro);
    SimulateRequest request = simulate_request(ro);
    SimulateHooks hooks;
    hooks.plan = command_hooks(observer);
    hooks.plan.progress = [&](uint64_t done, uint64_t total) {
      if (!sweep_bar) sweep_bar.emplace(!ro.quiet && isatty(2));
      sweep_bar->update(done, total);
    };
    hooks.trial_progress = [&](size_t done, size_t total) {
      if (!trial_bar) trial_bar.emplace(!ro.quiet && isatty(2), "trials");
      trial_bar->update(done, total);
    };
    hooks.trial_block = my_block_of;
    simulated = run_simulate_request(std::move(request), std::move(hooks));
    if (interrupted()) throw Interrupted();
  });
  if (status >= 0) return status;
  SimulateResult& result = *simulated;
  gather_trials(result);
  if (!mpi_root()) return 0;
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

}  // namespace graspmap::app

extern "C" int graspmap_command_run(const void* options) {
  using namespace graspmap::app;
  const RunOptions& o = *static_cast<const RunOptions*>(options);
  struct RanksGuard {  // MPI is finalised on every way out
    ~RanksGuard() { graspmap::ranks_stop(); }
  } ranks_guard;
  return run_reporting_failures(
      [&] {
        start_ranks(o);
        return run_simulate(o);
      },
      this_rank_reports);
}
