#!/bin/sh
# The out-of-tree plugin path end to end (docs/plugin-abi.md):
#   1. install this build into a scratch prefix,
#   2. configure and build docs/examples/example_metric against that prefix
#      with find_package(graspmap) + graspmap_add_plugin(),
#   3. run `graspmap plan --metric region-fill --plugin-dir <example build>`
#      and `graspmap plugins --plugin-dir <example build>`.
# Usage: test_example_metric.sh CMAKE BUILD_DIR SOURCE_DIR GRASPMAP_EXE [C_COMPILER]
# Everything it writes lives in one temporary folder, removed on exit.
set -eu

CMAKE=$1
BUILD=$2
SOURCE=$3
EXE=$4
CC_ARG=${5:-}

TMP=$(mktemp -d "${TMPDIR:-/tmp}/graspmap_example_XXXXXX")
trap 'rm -rf "$TMP"' EXIT INT TERM
unset GRASPMAP_PLUGIN_PATH || true

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

PREFIX=$TMP/prefix
EXB=$TMP/example-build
OUT=$TMP/out

echo "== install $BUILD -> $PREFIX"
"$CMAKE" --install "$BUILD" --prefix "$PREFIX" >"$TMP/install.log" 2>&1 ||
  { cat "$TMP/install.log" >&2; fail "cmake --install failed"; }
for f in include/graspmap/plugin_abi.h include/graspmap/scoring.h include/graspmap/abi/version.h \
         include/graspmap/abi/common.h include/graspmap/abi/metric.h include/graspmap/abi/reader.h \
         include/graspmap/abi/exporter.h include/graspmap/abi/plugin.h include/graspmap/abi/v1.h \
         lib/cmake/graspmap/graspmapConfig.cmake lib/cmake/graspmap/graspmapTargets.cmake \
         lib/cmake/graspmap/graspmapConfigVersion.cmake bin/graspmap; do
  [ -e "$PREFIX/$f" ] || fail "the install has no $f"
done
ls "$PREFIX"/lib*/graspmap/plugins/gm_metrics_thesis.so >/dev/null 2>&1 ||
  fail "the install has no built-in metric plugins"

echo "== configure and build the example against the installed package"
set -- -S "$SOURCE/docs/examples/example_metric" -B "$EXB" -DCMAKE_PREFIX_PATH="$PREFIX" \
  -DCMAKE_BUILD_TYPE=Release
if [ -n "$CC_ARG" ]; then set -- "$@" -DCMAKE_C_COMPILER="$CC_ARG"; fi
if command -v ninja >/dev/null 2>&1; then set -- "$@" -G Ninja; fi
"$CMAKE" "$@" >"$TMP/configure.log" 2>&1 ||
  { cat "$TMP/configure.log" >&2; fail "configuring the example failed"; }
"$CMAKE" --build "$EXB" >"$TMP/build.log" 2>&1 ||
  { cat "$TMP/build.log" >&2; fail "building the example failed"; }
[ -f "$EXB/region_fill.so" ] || fail "the example build made no region_fill.so"

echo "== graspmap plan --metric region-fill"
"$EXE" plan --target builtin:box --leaf 0.01 --metric region-fill --param fill_target=0.75 \
  --plugin-dir "$EXB" --out "$OUT" --quiet >"$TMP/plan.log" 2>&1 ||
  { cat "$TMP/plan.log" >&2; fail "graspmap plan with the example metric failed"; }
J=$OUT/grasps.json
[ -f "$J" ] || fail "no grasps.json written"
grep -q '"name": "region-fill"' "$J" || fail "grasps.json does not name the metric region-fill"
grep -q '"fill_target": 0.75' "$J" || fail "grasps.json does not record the parameter fill_target=0.75"
grep -q '"score"' "$J" || fail "grasps.json has no scored grasp"

echo "== a parameter out of the declared range is refused"
if "$EXE" plan --target builtin:box --leaf 0.01 --metric region-fill --param fill_target=0 \
  --plugin-dir "$EXB" --out "$TMP/out0" --quiet >"$TMP/bad.log" 2>&1; then
  fail "fill_target=0 was accepted"
fi
grep -q "fill_target" "$TMP/bad.log" || { cat "$TMP/bad.log" >&2; fail "the refusal does not name fill_target"; }

echo "== graspmap plugins lists it (build tree and installed graspmap)"
for G in "$EXE" "$PREFIX/bin/graspmap"; do
  "$G" plugins --plugin-dir "$EXB" >"$TMP/plugins.log" 2>&1 ||
    { cat "$TMP/plugins.log" >&2; fail "$G plugins failed"; }
  grep -q "^  region-fill " "$TMP/plugins.log" || { cat "$TMP/plugins.log" >&2; fail "$G plugins does not list region-fill"; }
  grep -q "^  region-void " "$TMP/plugins.log" || { cat "$TMP/plugins.log" >&2; fail "$G plugins does not list region-void"; }
  grep -q "$EXB/region_fill.so" "$TMP/plugins.log" || fail "$G plugins does not show the example's path"
  grep -q "fill_target=1" "$TMP/plugins.log" || fail "$G plugins does not show fill_target's default"
  grep -q "^  superimposition+coplanarity " "$TMP/plugins.log" || fail "$G plugins lost the built-ins"
done
# The installed graspmap finds the installed built-ins, not the build tree's.
grep -q "$PREFIX/bin/../lib" "$TMP/plugins.log" || { cat "$TMP/plugins.log" >&2; fail "installed graspmap does not search its own prefix"; }
if grep -q "refused" "$TMP/plugins.log"; then cat "$TMP/plugins.log" >&2; fail "a plugin was refused"; fi

echo "PASS"
