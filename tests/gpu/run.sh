#!/usr/bin/env bash
# The GPU checks of the cuda backend, to run wherever a GPU is:
#   bash tests/gpu/run.sh   (on a machine set up with scripts/install-deps.sh;
#                            builds ./build with scripts/build.sh if it is missing)
# 1. the GpuDevice tests (tests/unit/test_cuda_device.cpp): CPU against GPU
#    on the built-in satellite (dense and sparse layouts) and a large box:
#    identical surface, normals and probe terms, every score within 1e-12,
#    the same best grasps (spec section 7);
# 2. whole plans as a user runs them: map.ply of metrics 1, 5 and 7 (no
#    transcendental function in them) byte for byte, cpu against cuda;
# 3. the speed-up: candidates per second of the GPU against the CPU path
#    with all cores, same machine, same input.
# Ends with one line "N passed, M failed". Without a usable GPU every check
# fails, saying why.
set -u
cd "$(dirname "$0")/../.."
BUILD=${GRASPMAP_BUILD_DIR:-build}
G=$BUILD/bin/graspmap
if [ ! -x "$G" ] || [ ! -x "$BUILD/bin/graspmap_tests" ]; then
  bash scripts/build.sh >/dev/null || { echo "build failed"; echo "0 passed, 1 failed"; exit 1; }
fi
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "PASS $*"; }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }
unset GRASPMAP_CUDA_EMULATE
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# 1. the device tests, one line each
"$BUILD/bin/graspmap_tests" --gtest_filter='*GpuDevice*' >"$TMP/gtest.txt" 2>&1
grep -E "^device:|candidates, cpu" "$TMP/gtest.txt"
while read -r line; do
  case "$line" in
    "[       OK ]"*) ok "${line#\[       OK \] }" ;;
    "[  FAILED  ]"*"ms)") bad "${line#\[  FAILED  \] }" ;;
    "[  SKIPPED ]"*"ms)") bad "${line#\[  SKIPPED \] } (skipped: $(grep -m1 -A1 'Skipped' "$TMP/gtest.txt" | tail -1))" ;;
  esac
done < <(grep -E '^\[ +(OK|FAILED|SKIPPED) +\] .*\([0-9]+ ms\)$' "$TMP/gtest.txt")
grep -q "Failure" "$TMP/gtest.txt" && grep -m5 -B2 -A6 "Failure" "$TMP/gtest.txt"

# 2. and 3. whole plans, timed by graspmap's own "scored ... candidates in S s"
rate() { sed -n 's/^scored *\([0-9]*\) candidates in \([0-9.]*\) s.*/\1 \2/p' "$1"; }
for spec in "builtin:satellite 0.005" "builtin:box:0.8x0.6x0.4 0.004"; do
  set -- $spec
  for b in cpu cuda; do
    "$G" plan --target "$1" --leaf "$2" --metric 1,5,7 --rolls 8 --backend "$b" --formats ply \
      --out "$TMP/$b" >"$TMP/$b.txt" 2>"$TMP/$b.err"
    echo $? >"$TMP/$b.rc"
  done
  if [ "$(cat "$TMP/cpu.rc")" != 0 ] || [ "$(cat "$TMP/cuda.rc")" != 0 ]; then
    bad "plan $1 at $2 m: $(tail -1 "$TMP/cuda.err") $(tail -1 "$TMP/cpu.err")"
    continue
  fi
  same=1
  for m in superimposition coplanarity superimposition+coplanarity; do
    cmp -s "$TMP/cpu/$m/map.ply" "$TMP/cuda/$m/map.ply" || { same=0; echo "  $m/map.ply differs"; }
  done
  if [ $same = 1 ]; then ok "plan $1 at $2 m: map.ply of metrics 1, 5, 7 identical, cpu and cuda"; else bad "plan $1 at $2 m: map.ply"; fi
  read -r n_cpu s_cpu <<<"$(rate "$TMP/cpu.txt")"
  read -r n_gpu s_gpu <<<"$(rate "$TMP/cuda.txt")"
  threads=$(sed -n 's/.* on \([0-9]*\) threads.*/\1/p' "$TMP/cpu.txt")
  awk -v n="$n_cpu" -v a="$s_cpu" -v b="$s_gpu" -v t="$threads" -v what="$1 at $2 m" 'BEGIN {
    printf "speed-up %s: %d candidates (3 metrics), cpu %.3f s on %s threads (%.0f/s), gpu %.3f s (%.0f/s): %.1fx\n",
           what, n, a, t, n / a, b, n / b, a / b }'
  grep -h "^graspmap: device" "$TMP/cuda.err"
  rm -rf "$TMP/cpu" "$TMP/cuda"
done
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
