#!/usr/bin/env python3
"""Whole `graspmap plan` runs of two builds of graspmap, alternating, on one input.

    bench/ab_whole_run.py OLD_GRASPMAP NEW_GRASPMAP [--runs N] [--threads N] -- PLAN_ARGS...

Each run is one process pinned with `taskset` (core 0, or cores 0..N-1 with
--threads N), writing only grasps.json (`--formats json --quiet`) into a
scratch folder. Printed per build: the medians and the minima of the wall
clock, the CPU time of the process (user + sys, from wait4, in microseconds),
the peak RSS and grasps.json's `seconds` (load, prepare, score); then the
median of the pairs' CPU and wall ratios (old / new). On a machine others
share, the CPU time is what to compare, and the minima of the wall clock are
closer to a quiet machine's than the medians.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def one_run(exe, args, threads, folder):
    cores = "0" if threads == 1 else "0-%d" % (threads - 1)
    shutil.rmtree(folder, ignore_errors=True)
    command = ["taskset", "-c", cores, exe, "plan", *args, "--threads", str(threads), "--formats", "json",
               "--quiet", "--out", folder]
    t0 = time.perf_counter()
    p = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    if status != 0:
        sys.exit("ab_whole_run.py: failed (status %d): %s\n%s" % (status, " ".join(command), p.stderr.read().decode()))
    seconds = json.load(open(os.path.join(folder, "grasps.json")))["seconds"]
    return [wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0,
            seconds.get("load", 0.0), seconds.get("prepare", 0.0), seconds.get("score", 0.0)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    argv = sys.argv[1:]
    split = argv.index("--") if "--" in argv else len(argv)
    o = ap.parse_args(argv[:split])
    args = argv[split + 1:]
    if o.runs < 1 or o.threads < 1 or not args:
        sys.exit("ab_whole_run.py: give --runs >= 1, --threads >= 1 and the plan arguments after --")
    builds = {"old": o.old, "new": o.new}
    rows = {b: [] for b in builds}
    with tempfile.TemporaryDirectory() as scratch:
        for _ in range(o.runs):
            for b, exe in builds.items():
                rows[b].append(one_run(exe, args, o.threads, os.path.join(scratch, b)))
    print("plan %s --threads %d, %d runs each, alternating" % (" ".join(args), o.threads, o.runs))
    print("%-12s %7s %7s %7s %7s %7s %7s" % ("build", "wall s", "cpu s", "RSS MiB", "load", "prepare", "score"))
    for how, f in (("median", statistics.median), ("min", min)):
        for b in builds:
            print("%-12s %7.3f %7.3f %7.1f %7.4f %7.4f %7.4f" % ((b + " " + how,) + tuple(
                f(r[i] for r in rows[b]) for i in range(6))))
    pairs = list(zip(rows["old"], rows["new"]))
    print("old / new: CPU %.3f, wall %.3f (medians of the pairs' ratios)" % (
        statistics.median(a[1] / b[1] for a, b in pairs), statistics.median(a[0] / b[0] for a, b in pairs)))


if __name__ == "__main__":
    main()
