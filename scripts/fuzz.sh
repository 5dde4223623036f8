#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, preset `fuzz`: clang with ASan +
# UBSan) into ./build-fuzz and runs every one for SECONDS (default 60) on its
# seed corpus tests/fuzz/corpus/<target>/ (read only; new inputs go to
# build-fuzz/corpus-work/<target>/, crashes to build-fuzz/artifacts/).
#   bash scripts/fuzz.sh            # 60 s per target
#   bash scripts/fuzz.sh 3600       # a longer local run: an hour per target
#   bash scripts/fuzz.sh 10 fuzz_params   # only the named targets
# Exits non-zero when any target crashes, leaks, hangs or breaks an invariant.
# GRASPMAP_FUZZ_SEED=N fixes libFuzzer's random seed and starts from the committed
# seeds only (CI: nearly the same inputs on every machine); GRASPMAP_FUZZ_RUNS=N stops a
# target after N inputs (CI: at most that many, whatever the machine's speed);
# GRASPMAP_FUZZ_SKIP="a b" leaves targets out (see tests/fuzz/README.md for
# the known third-party findings).
set -euo pipefail
cd "$(dirname "$0")/.."
SECS=${1:-60}
shift || true
BUILD_DIR=build-fuzz
# The sanitizer builds carry debug info: let ccache hit across checkouts.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --parallel "$(nproc)"

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for b in "$BUILD_DIR"/fuzz/fuzz_*; do [ -x "$b" ] && targets+=("$(basename "$b")"); done
fi
mkdir -p "$BUILD_DIR/artifacts" "$BUILD_DIR/logs"
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
failed=()
total=0
for t in "${targets[@]}"; do
  bin="$BUILD_DIR/fuzz/$t"
  [ -x "$bin" ] || { echo "fuzz: no target $t in $BUILD_DIR/fuzz" >&2; exit 1; }
  work="$BUILD_DIR/corpus-work/$t"
  # With a fixed seed the run starts from the committed seeds alone, so the
  # inputs it tries are nearly the same on every machine. Not exactly: the
  # mutations follow coverage, and a slower machine or a libFuzzer reload can
  # take another branch (CI found the empty-faces PLY abort at input 933 where
  # this machine's 3000 inputs with seed 1 passed). A finding is a real bug:
  # reproduce it from the artifact, not by rerunning the seed.
  [ -n "${GRASPMAP_FUZZ_SEED:-}" ] && rm -rf "$work"
  mkdir -p "$work"
  seeds=()
  [ -d "tests/fuzz/corpus/$t" ] && seeds+=("tests/fuzz/corpus/$t")
  log="$BUILD_DIR/logs/$t.log"
  case " ${GRASPMAP_FUZZ_SKIP:-} " in *" $t "*) echo "fuzz: $t skipped (GRASPMAP_FUZZ_SKIP)"; continue ;; esac
  extra=()
  [ -n "${GRASPMAP_FUZZ_SEED:-}" ] && extra+=(-seed="$GRASPMAP_FUZZ_SEED")
  [ -n "${GRASPMAP_FUZZ_RUNS:-}" ] && extra+=(-runs="$GRASPMAP_FUZZ_RUNS")
  # assimp and PCL are not ours and leak on some malformed files: leaks are
  # checked in the targets whose whole parser is graspmap's.
  # LeakSanitizer's report at exit is turned off with them too.
  asan="$ASAN_OPTIONS"
  case "$t" in fuzz_mesh_*|fuzz_cloud_*) extra+=(-detect_leaks=0); asan="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" ;; esac
  rc=0
  t0=$(date +%s.%N)
  ASAN_OPTIONS="$asan" "$bin" "${extra[@]}" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$BUILD_DIR/artifacts/$t-" "$work" "${seeds[@]}" >"$log" 2>&1 || rc=$?
  took=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  total=$((total + ${execs:-0}))
  if [ "$rc" -ne 0 ]; then
    failed+=("$t")
    echo "fuzz: $t FAILED (exit $rc) after ${execs:-?} executions; see $log and $BUILD_DIR/artifacts/" >&2
    grep -E 'ERROR|SUMMARY|invariant|Test unit written' "$log" | head -20 >&2 || true
  else
    echo "fuzz: $t ok: ${execs:-?} executions in ${took}s of at most ${SECS}s (${rate:-?}/s, ${cov:-cov ?}), 0 crashes"
  fi
done
echo "fuzz: ${#targets[@]} targets, $total executions, ${#failed[@]} failing${failed:+: ${failed[*]}}"
[ ${#failed[@]} -eq 0 ]
