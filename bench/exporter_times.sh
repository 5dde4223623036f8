#!/usr/bin/env bash
# Where the writing of one `graspmap plan` run goes: the CPU seconds and the
# wall seconds of each output file, read from a CPU-clock profile of the
# whole process (perf, one sample per millisecond of CPU on any thread) cut
# at the moments the exporters open their files (strace). Most exporters
# encode a file whole and then open it, so a file's window runs from the
# previous file's opening to its own; the first window starts where the
# write phase does (grasps.json `seconds.write` before its own opening).
# map.ply is the exception: it opens its output first and streams into it,
# so its encoding falls in the next file's window (map.ot's, by default).
#
#   bench/exporter_times.sh GRASPMAP OUT_DIR [plan arguments...]
#
# Prints the phases of grasps.json `seconds`, then one line per file: wall
# seconds, CPU seconds. Needs perf (linux-perf) and strace, and
# kernel.perf_event_paranoid low enough for a user's own processes.
set -euo pipefail
bin=$1
out=$2
shift 2
work=$(mktemp -d)
trap '[ $? -eq 0 ] && rm -rf "$work" || echo "exporter_times: traces kept in $work" >&2' EXIT
rm -rf "$out"
perf record -q -k CLOCK_REALTIME -e cpu-clock -c 1000000 -o "$work/perf.data" -- \
  strace -f -ttt -s 4096 -e trace=openat -o "$work/strace" "$bin" plan --out "$out" --quiet "$@" >/dev/null
perf script -i "$work/perf.data" -F comm,time 2>/dev/null | awk '$1 == "graspmap" {sub(":", "", $2); print $2}' \
  >"$work/samples"
python3 - "$work/strace" "$work/samples" "$out/grasps.json" <<'PY'
import bisect, json, re, sys
opens = []
for line in open(sys.argv[1]):
    m = re.search(r'^\d+\s+([0-9.]+) openat\(.*"[^"]*/\.([^"/]+)\.tmp\.\d+\.\d+"', line)
    if m: opens.append((float(m.group(1)), m.group(2)))
samples = sorted(float(t) for t in open(sys.argv[2]))
seconds = json.load(open(sys.argv[3]))["seconds"]
print("phases (grasps.json seconds): " + ", ".join(f"{k} {v:.2f} s" for k, v in seconds.items()))
json_open = next(t for t, name in opens if name == "grasps.json")
start = json_open - seconds["write"]
cpu = lambda a, b: (bisect.bisect_right(samples, b) - bisect.bisect_right(samples, a)) / 1000.0
print(f"{'file':<16} {'wall s':>8} {'CPU s':>8}")
total = 0.0
for t, name in opens:
    print(f"{name:<16} {t - start:8.2f} {cpu(start, t):8.2f}")
    total += cpu(start, t)
    start = t
print(f"{'all files':<16} {'':>8} {total:8.2f}")
print(f"whole process CPU {len(samples) / 1000.0:.2f} s")
PY
