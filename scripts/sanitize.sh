#!/usr/bin/env bash
# Builds the test suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset `asan`, GCC) into ./build-asan and runs the engine, io and plugin
# tests there. Any sanitizer report fails the test it happens in.
#   bash scripts/sanitize.sh                 # the whole selection
#   bash scripts/sanitize.sh -R PluginHost   # extra ctest arguments
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake --preset asan >/dev/null
cmake --build --preset asan --parallel "$(nproc)"
# Left out: the out-of-tree example (it reconfigures a whole CMake project,
# not sanitizer work) and the real-scan CLI run (minutes under ASan; the
# same code paths run on the small targets), and the MPI tests (the preset
# builds without MPI, where they skip; Open MPI's own allocations would fill
# LeakSanitizer's report).
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ctest --preset asan --parallel "$(nproc)" \
  -E '^(plugin_example_out_of_tree|Cli\.RealOctomapFileIsGuardedAndPlansWithAWideGripper|Mpi\..*)$' "$@" 2>&1 | tee "$log"; then
  exit 0
fi
# LeakSanitizer's own stop-the-world tracer now and then crashes at a
# process's exit ("Tracer caught signal 11", google/sanitizers#1353): the
# sanitizer failing, not reporting. Only when that is in the log and no
# sanitizer report is, the failed tests run once more, one at a time; a
# real failure fails again.
if grep -q 'Tracer caught signal' "$log" &&
  ! grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer: detected)|runtime error:' "$log"; then
  echo "== sanitize.sh: LeakSanitizer's tracer crashed at a process exit (no sanitizer report); the failed tests once more"
  ctest --preset asan --rerun-failed
else
  exit 1
fi
