#!/bin/sh
# The modules' refusals (engine/include/graspmap/build_module.hpp): a copy of
# the executable whose modules folder is missing, holds a module of another
# build, or holds a library that is not a module must refuse `depthmap` in
# one line naming the module, exit 1 and write nothing; the executable's own
# tree must run it. With MPIEXEC, `plan --backend mpi` under two ranks
# without graspmap_mpi.so is refused once, in one line, too.
# Usage: test_command_modules.sh GRASPMAP STALE_MODULE OTHER_LIBRARY [MPIEXEC]
set -u
exe=$1 stale=$2 other=$3 mpiexec=${4:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/bin" "$tmp/lib/graspmap/modules"
cp "$exe" "$tmp/bin/graspmap"
status=0
args="depthmap --target builtin:box:0.2x0.2x0.02 --leaf 0.01 --eye 0.05 0.02 1 --look-at 0 0 0 --quiet"

# expect_refusal WHAT TEXT: depthmap exits 1 with one line holding TEXT and writes no output folder
expect_refusal() {
  rm -rf "$tmp/out"
  "$tmp/bin/graspmap" $args --out "$tmp/out" >"$tmp/stdout" 2>"$tmp/stderr"
  rc=$?
  lines=$(wc -l <"$tmp/stderr")
  if [ $rc -ne 1 ] || [ "$lines" -ne 1 ] || ! grep -q "$2" "$tmp/stderr" ||
     ! grep -q "graspmap_cmd_depthmap.so" "$tmp/stderr" || [ -e "$tmp/out" ]; then
    echo "FAIL ($1): exit $rc, $lines line(s) on stderr, expected exit 1 and one line with '$2':"
    cat "$tmp/stderr"
    status=1
  else
    echo "ok ($1): $(cat "$tmp/stderr")"
  fi
}

expect_refusal "no module" "which is missing"
cp "$stale" "$tmp/lib/graspmap/modules/graspmap_cmd_depthmap.so"
expect_refusal "module of another build" "belongs to another build (0.0.0 another build;"
cp "$other" "$tmp/lib/graspmap/modules/graspmap_cmd_depthmap.so"
expect_refusal "not a module" "is not a graspmap module"
chmod 0666 "$tmp/lib/graspmap/modules/graspmap_cmd_depthmap.so"
expect_refusal "module writable by others" "which is refused; the file is world-writable"

# The executable's own tree: the module runs and writes the five files.
rm -rf "$tmp/out"
if "$exe" $args --out "$tmp/out" && [ "$(ls "$tmp/out" | wc -l)" -eq 5 ]; then
  echo "ok (the build's module): $(ls "$tmp/out" | tr '\n' ' ')"
else
  echo "FAIL (the build's module): depthmap did not write its five files"
  status=1
fi
if [ -n "$mpiexec" ]; then
  rm -rf "$tmp/out"
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none \
    timeout 120 "$mpiexec" -np 2 --oversubscribe --bind-to none "$tmp/bin/graspmap" plan --target builtin:box \
    --metric 7 --backend mpi --formats json --quiet --out "$tmp/out" >"$tmp/stdout" 2>"$tmp/stderr"
  rc=$?
  if [ $rc -ne 1 ] || [ "$(grep -c "graspmap_mpi.so, which is missing" "$tmp/stderr")" -ne 1 ] || [ -e "$tmp/out" ]; then
    echo "FAIL (no MPI module): exit $rc, expected exit 1 and one line naming graspmap_mpi.so:"
    cat "$tmp/stderr"
    status=1
  else
    echo "ok (no MPI module): $(grep graspmap_mpi.so "$tmp/stderr")"
  fi
fi
exit $status
