#!/usr/bin/env bash
# Times `graspmap update` against a full `graspmap plan` of the same changed
# target (whole process, CPU time, median of 3 runs each) and checks that both wrote
# the same map.ply and grasps.json. Cases: the built-in satellite with a
# 12 cm box added to its +x face and removed again, and the bunny scan
# bun0.pcd merged with bun4.pcd (../shared/data/pcl).
#
#   scripts/bench-update.sh GRASPMAP [WORKDIR]
#
# Prints one line per case: candidate voxels scored again, the two medians
# and their ratio. GRASPMAP_BENCH_FORMATS picks the outputs (default ply,json);
# GRASPMAP_BENCH_FLAGS adds plan options to every run of every case (e.g.
# "--approach-clearance 0.05", "--depths=-0.004,0.003,0.012").
set -euo pipefail
bin=$1
work=${2:-$(mktemp -d)}
data=${GRASPMAP_DATA:-$(cd "$(dirname "$0")/../.." && pwd)/shared/data}
formats=${GRASPMAP_BENCH_FORMATS:-ply,json}
threads=${GRASPMAP_BENCH_THREADS:-2}
mkdir -p "$work"

# A 12 cm cube against the bus's +x face (x 0.50 -> 0.62), as a .bt at 1 cm.
cat >"$work/part.obj" <<'OBJ'
v 0.50 0.20 0.20
v 0.62 0.20 0.20
v 0.62 0.32 0.20
v 0.50 0.32 0.20
v 0.50 0.20 0.32
v 0.62 0.20 0.32
v 0.62 0.32 0.32
v 0.50 0.32 0.32
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
OBJ
"$bin" voxelize "$work/part.obj" --leaf 0.01 -o "$work/part.bt" --quiet

# median_seconds CMD...: the median CPU time (user + sys) of three runs of
# CMD, which other processes' load does not inflate the way it does wall time.
median_seconds() {
  python3 - "$@" <<'PY'
import os, subprocess, sys
t = []
for _ in range(3):
    p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL)
    _, status, use = os.wait4(p.pid, 0)
    if status != 0:
        sys.exit(f"{sys.argv[1]} failed")
    t.append(use.ru_utime + use.ru_stime)
print(f"{sorted(t)[1]:.3f}")
PY
}

# case NAME "OLD TARGET FLAGS" "NEW TARGET FLAGS" "OTHER FLAGS"
run_case() {
  local name=$1 old=$2 new=$3 flags="$4 ${GRASPMAP_BENCH_FLAGS:-}"
  local d="$work/$name"
  rm -rf "$d" && mkdir -p "$d"
  # shellcheck disable=SC2086
  "$bin" plan $old $flags --threads "$threads" --quiet --state --formats "$formats" --out "$d/old"
  # shellcheck disable=SC2086
  local full upd line
  full=$(median_seconds "$bin" plan $new $flags --threads "$threads" --quiet --formats "$formats" --out "$d/full")
  # shellcheck disable=SC2086
  upd=$(median_seconds "$bin" update --from "$d/old" $new $flags --threads "$threads" --quiet --formats "$formats" --out "$d/update")
  # shellcheck disable=SC2086
  line=$("$bin" update --from "$d/old" $new $flags --threads "$threads" --formats "$formats" --out "$d/update" | grep '^update')
  local same=identical
  cmp -s "$d/full/map.ply" "$d/update/map.ply" || same="map.ply DIFFERS"
  for f in "$d/full/grasps.json" "$d/update/grasps.json"; do
    python3 -c 'import json,sys
d=json.load(open(sys.argv[1]))
for k in ("engine","run","seconds"): d.pop(k,None)
print(json.dumps(d,sort_keys=True))' "$f" >"$f.stripped"
  done
  cmp -s "$d/full/grasps.json.stripped" "$d/update/grasps.json.stripped" || same="$same, grasps.json DIFFERS"
  python3 -c 'import sys; f,u=map(float,sys.argv[1:3]); print(f"{sys.argv[3]}: full {f:.3f} s, update {u:.3f} s, ratio {u/f:.3f}; {sys.argv[4]}; {sys.argv[5]}")' \
    "$full" "$upd" "$name" "${line#update   }" "$same"
}

run_case sat-add "--target builtin:satellite" "--target builtin:satellite --target $work/part.bt" ""
run_case sat-remove "--target builtin:satellite --target $work/part.bt" "--target builtin:satellite" ""
run_case bunny "--target $data/pcl/bun0.pcd" "--target $data/pcl/bun0.pcd --target $data/pcl/bun4.pcd" "--leaf 0.002"
