#!/usr/bin/env bash
# Whole-process timing of `graspmap plan` against the 2021 engine (gp_node of
# aut-o-magic/grasp-planning-engine) on the same OctoMap .bt files, one core.
#
#   bench/whole_run.sh [--graspmap BIN] [--old GP_NODE] [--inputs DIR]
#                      [--runs N] [--threads N] [--cases LIST]
#
# Each case is INPUT.bt:METRIC; the default cases are the three inputs of
# docs/performance.md (box_1cm, box_5mm, satellite_1cm in --inputs) with the
# metrics 1, 4 and 7 (4 only at 5 mm). For each case the programs run in
# turn, N times each (graspmap, 2021 engine, graspmap, ...), pinned to core 0
# with `taskset -c 0`; a run's CPU time is user + sys of the process
# (/usr/bin/time), since the wall clock of a shared machine also counts the
# other users. Printed per case: the median CPU time and wall time of each
# program, the peak RSS, and the ratio, the median of the pairs' CPU-time
# ratios (2021 / graspmap). Without --old only graspmap runs.
#
# Where gnuplot is not installed, a stub that reads and drops its input takes
# the 2021 engine's histogram plot.
#
# --threads N (default 1) is graspmap's --threads; with N > 1 the runs are
# pinned to cores 0..N-1 and the wall time is what to compare.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
graspmap=$here/build/bin/graspmap
old=""
inputs=/work/old2021/inputs
runs=3
threads=1
cases=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --graspmap) graspmap=$2; shift 2 ;;
    --old) old=$2; shift 2 ;;
    --inputs) inputs=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --cases) cases=$2; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "whole_run.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ -x $graspmap ]] || { echo "whole_run.sh: graspmap '$graspmap' is not executable: build it or pass --graspmap" >&2; exit 2; }
[[ -z $old || -x $old ]] || { echo "whole_run.sh: 2021 engine '$old' is not executable: build it (docs/performance.md) or leave --old out" >&2; exit 2; }
[[ $runs =~ ^[1-9][0-9]*$ ]] || { echo "whole_run.sh: --runs '$runs' must be a positive integer" >&2; exit 2; }
[[ $threads =~ ^[1-9][0-9]*$ ]] || { echo "whole_run.sh: --threads '$threads' must be a positive integer" >&2; exit 2; }
if [[ -z $cases ]]; then
  cases="box_1cm.bt:1 box_1cm.bt:7 box_5mm.bt:1 box_5mm.bt:4 box_5mm.bt:7 satellite_1cm.bt:1 satellite_1cm.bt:7"
fi
cores=0
[[ $threads -gt 1 ]] && cores=0-$((threads - 1))

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# One timed process: prints "cpu_s wall_s peak_kib".
timed() {
  local log=$work/time.txt
  if ! (cd "$work/run" && /usr/bin/time -o "$log" -f '%U %S %e %M' taskset -c "$cores" "$@" >"$work/out.txt" 2>&1); then
    echo "whole_run.sh: failed: $* (last lines below)" >&2
    tail -5 "$work/out.txt" >&2
    exit 1
  fi
  awk '{ printf "%.3f %.3f %d\n", $1 + $2, $3, $4 }' "$log"
}

median() { sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

mkdir -p "$work/run" "$work/bin"
# The 2021 engine pipes its score histogram to gnuplot at the end; where none is
# installed a stub takes the data (otherwise the engine may die of SIGPIPE).
if [[ -n $old ]] && ! command -v gnuplot >/dev/null; then
  printf '#!/bin/sh\nexec cat >/dev/null\n' >"$work/bin/gnuplot"
  chmod +x "$work/bin/gnuplot"
  export PATH=$work/bin:$PATH
fi
echo "graspmap: $graspmap (--threads $threads, cores $cores)"
[[ -n $old ]] && echo "2021 engine: $old"
echo "runs: $runs per program, alternating; CPU = user + sys; ratio = median of the pairs' CPU ratios"
echo
printf '| %-18s | %-6s | %-24s | %-24s | %-7s |\n' input metric "2021 CPU / wall / RSS" "graspmap CPU / wall / RSS" ratio
printf '| %-18s | %-6s | %-24s | %-24s | %-7s |\n' --- --- --- --- ---
for c in $cases; do
  file=${c%%:*}
  metric=${c##*:}
  path=$inputs/$file
  [[ -f $path ]] || { echo "whole_run.sh: input '$path' not found: make it with graspmap voxelize (docs/performance.md)" >&2; exit 2; }
  : >"$work/new.txt"; : >"$work/old.txt"; : >"$work/ratio.txt"
  for ((r = 0; r < runs; r++)); do
    rm -rf "$work/run/out"
    read -r ncpu nwall nrss < <(timed "$graspmap" plan --target "$path" --gripper simple --metric "$metric" \
      --threads "$threads" --formats json --quiet --out "$work/run/out")
    echo "$ncpu $nwall $nrss" >>"$work/new.txt"
    if [[ -n $old ]]; then
      read -r ocpu owall orss < <(timed "$old" --target "$path" --use_simple_gripper \
        --gp_algorithm "$metric" --global_analysis)
      echo "$ocpu $owall $orss" >>"$work/old.txt"
      awk -v o="$ocpu" -v n="$ncpu" 'BEGIN { printf "%.6f\n", (n > 0 ? o / n : 0) }' >>"$work/ratio.txt"
    fi
  done
  col() { awk -v k="$2" '{ print $k }' "$1" | median; }
  summary() { echo "$(col "$1" 1) s / $(col "$1" 2) s / $(col "$1" 3 | awk '{ printf "%d", $1 / 1024 }') MiB"; }
  new=$(summary "$work/new.txt")
  if [[ -n $old ]]; then
    oldc=$(summary "$work/old.txt")
    ratio="$(median <"$work/ratio.txt" | awk '{ printf "%.1fx", $1 }')"
  else
    oldc="-"; ratio="-"
  fi
  printf '| %-18s | M%-5s | %-24s | %-24s | %-7s |\n' "$file" "$metric" "$oldc" "$new" "$ratio"
done
