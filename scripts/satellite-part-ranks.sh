#!/usr/bin/env bash
# Where the built-in satellite's thin parts (boom, grapple bar, launch-adapter
# ring; docs/targets.md) rank among its best grasps, with and without
# --depths: for each part, the score of its best grasp, that grasp's place in
# the whole sorted list (first by list order, and by score alone: 1 + the
# grasps scoring higher, ties being broken by voxel order) and how many of
# the first TOP grasps lie on it (docs/validation.md).
# Usage: scripts/satellite-part-ranks.sh GRASPMAP [DEPTHS] [TOP] [OUT] [LEAF]
set -euo pipefail
exe=${1:?usage: $0 GRASPMAP [DEPTHS] [TOP] [OUT] [LEAF]}
depths=${2:-0,0.005,0.01,0.015}
top=${3:-200}
out=${4:-/tmp/satellite-part-ranks}
leaf=${5:-0.005}  # 5 mm: each default depth a whole number of voxels
# Every grasp the suppression keeps (far more than the satellite has).
common=(plan --target builtin:satellite --leaf "$leaf" --gripper robotiq-2f85 --top 100000 --formats json --quiet)
"$exe" "${common[@]}" --out "$out/one"
"$exe" "${common[@]}" --depths "$depths" --out "$out/depths"
python3 - "$out/one/grasps.json" "$out/depths/grasps.json" "$depths" "$top" <<'PY'
import json, math, sys

# A part holds a grasp when its voxel's centre lies inside the part's solid
# (the reader's own rule for occupancy); the boom outside the bus only.
def boom(x, y, z):
    return -2.0 <= x <= -0.5 and (y + 0.3) ** 2 + (z - 0.4) ** 2 <= 0.02 ** 2
def grapple_bar(x, y, z):
    return 0.58 <= x <= 0.61 and 0.18 <= y <= 0.21 and -0.35 <= z <= 0.15
def adapter_ring(x, y, z):
    r = math.hypot(x, y)
    return (0.275 <= r <= 0.30 and -0.68 <= z <= -0.60) or (0.275 <= r <= 0.33 and -0.70 <= z <= -0.68)
parts = [("boom", boom), ("grapple bar", grapple_bar), ("adapter ring", adapter_ring)]

top = int(sys.argv[4])

def ranks(path):
    doc = json.load(open(path))
    h = doc["target"]["resolution"]
    scores = [g["score"] for g in doc["grasps"]]
    found = {}
    for g in doc["grasps"]:
        c = [(v + 0.5) * h for v in g["voxel"]]
        for name, inside in parts:
            if inside(*c):
                if name not in found:
                    higher = sum(s > g["score"] for s in scores)
                    found[name] = [g["rank"], higher + 1, g["score"], g.get("standoff"), 0]
                if g["rank"] <= top:
                    found[name][4] += 1
    return len(doc["grasps"]), found

def cell(f, depths):
    if not f:
        return "none"
    at = f", at {f[3]} m" if depths else ""
    return f"{f[2]:.4f}{at}; {f[0]} ({f[1]}); {f[4]}"

n1, one = ranks(sys.argv[1])
n2, many = ranks(sys.argv[2])
print(f"Best grasp on each part: score; its rank in the list (by score alone); parts' grasps in the top {top}.")
print(f"Grasps kept: {n1} at one standoff, {n2} with --depths {sys.argv[3]}.")
print()
print(f"| part | one standoff (0) | --depths {sys.argv[3]} |")
print("| --- | --- | --- |")
for name, _ in parts:
    print(f"| {name} | {cell(one.get(name), False)} | {cell(many.get(name), True)} |")
PY
