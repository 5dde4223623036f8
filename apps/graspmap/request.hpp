// From the command line's options to the plan facade's request
// (graspmap/plan/plan.hpp), and what the command shows while it runs.
#pragma once

#include <atomic>
#include <functional>

#include "graspmap/plan/plan.hpp"
#include "graspmap/plugin_host.hpp"
#include "options.hpp"
#include "plugin_notes.hpp"

namespace graspmap::app {

// --depths as numbers (empty when not given); throws one line for an empty
// item, a non-number, a repeat, more than 255, or --standoff given too.
std::vector<double> depth_list(const RunOptions& o);

// Validates the numeric options that CLI11 cannot (ranges); throws.
void validate_options(const RunOptions& o);

// What every command that prepares a target does first: validates, sets the
// memory budget (--max-memory) and installs the SIGINT/SIGTERM handlers.
void start_run(const RunOptions& o);

// True once SIGINT or SIGTERM arrived (installed by start_run).
const std::atomic<bool>& interrupted();

// --target (or the positional targets) and the reader flags.
TargetSources target_sources(const RunOptions& o);

// --layout's value; throws for a name that is not a layout.
GridLayout layout_option(const std::string& name);

// The request of `plan`, `local` (RunOptions::at) or `info` (score false).
PlanRequest plan_request(const RunOptions& o, bool score);

// Prints what the facade reports while it prepares: plugin refusals and
// resolution warnings on stderr, the default leaf and the layout on stdout;
// nothing when quiet.
class CommandObserver : public PlanObserver {
 public:
  explicit CommandObserver(bool quiet) : quiet_(quiet) {}
  void plugin_refused(const PluginNote& n) override;
  void default_leaf_chosen(const std::string& why) override;
  void resolution_warning(const std::string& text) override;
  void layout_planned(const LayoutPlan& plan) override;
  void fragile_pattern_unmatched(const std::string& pattern, const std::vector<std::string>& labels) override;
  void fragile_box_empty(const std::string& box) override;

 private:
  bool quiet_;
};

// The observer and the interrupt flag.
PlanHooks command_hooks(CommandObserver& observer);

// Starts MPI for --backend mpi or a launcher's ranks (ranks_start,
// graspmap/backends/mpi/ranks.hpp), and prints its note unless quiet.
void start_ranks(const RunOptions& o);

// Whether this process reports a refusal or an error: every rank once MPI
// runs (each phase's outcome is then gathered), else only a launcher's rank 0.
bool this_rank_reports();

// One phase of a command on every rank (on_all_ranks, graspmap/backends/mpi/
// ranks.hpp): -1 when it succeeded everywhere, else the exit status, after
// removing the pending temporaries, rank 0 having said why once. Without
// MPI the phase just runs and its exceptions pass.
int on_every_rank(const std::function<void()>& phase);

}  // namespace graspmap::app
