#!/usr/bin/env bash
# One command from a fresh Debian 12 machine: install, build, run every test:
#   1. the Release build and its whole ctest suite (unit, integration, CLI);
#   2. the engine, io and plugin tests again under ASan + UBSan (scripts/sanitize.sh);
#   3. every libFuzzer target on its seed corpus (scripts/fuzz.sh): seed 1, at most
#      3000 inputs and 6 s a target (nearly the same inputs on every machine; see
#      tests/fuzz/README.md for why not exactly).
# GRASPMAP_FUZZ_SECONDS sets the seconds per fuzz target (default 6: 13 targets, about a minute and a half in all);
# GRASPMAP_TEST_QUICK=1 runs step 1 only. The last line is the ctest summary
# of step 1, repeated once steps 2 and 3 have passed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
BUILD_DIR=${GRASPMAP_BUILD_DIR:-build}
log="$BUILD_DIR/ctest-summary.log"
ctest --test-dir "$BUILD_DIR" --output-on-failure --parallel "$(nproc)" --timeout 900 | tee "$log"
if [ "${GRASPMAP_TEST_QUICK:-0}" = 1 ]; then exit 0; fi
t0=$SECONDS
echo "== sanitizers: ASan + UBSan (scripts/sanitize.sh)"
bash scripts/sanitize.sh
t1=$SECONDS
echo "== fuzzing: every target for ${GRASPMAP_FUZZ_SECONDS:-6} s (scripts/fuzz.sh)"
GRASPMAP_FUZZ_SEED=${GRASPMAP_FUZZ_SEED:-1} GRASPMAP_FUZZ_RUNS=${GRASPMAP_FUZZ_RUNS:-3000} bash scripts/fuzz.sh "${GRASPMAP_FUZZ_SECONDS:-6}"
t2=$SECONDS
echo "== test.sh: sanitizer suite passed in $((t1 - t0)) s, fuzz smoke passed in $((t2 - t1)) s"
echo "== test.sh: the Release suite's result:"
grep -E '^Total Test time' "$log" || true
grep -E 'tests passed, [0-9]+ tests failed out of' "$log" | tail -1
