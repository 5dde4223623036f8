#!/usr/bin/env bash
# Runs two graspmap binaries over the same matrix of jobs (every built-in
# target, every built-in metric, both grid layouts, a second gripper, the
# reference backend and `local`) and compares map.ply byte for byte and
# grasps.json apart from the fields that describe the run rather than the
# result (engine, run, seconds). For structural changes that must not change
# a bit of output.
#
#   scripts/compare-outputs.sh OLD_GRASPMAP NEW_GRASPMAP [WORKDIR]
#
# Exits 0 when every output is identical, 1 (naming the differing files)
# otherwise. COMPARE_IGNORE names further grasps.json keys that a change adds
# on purpose, comma separated, dotted for nested ones; a key under "grasps."
# is dropped from every grasp (e.g. target.mass_properties,grasps.com_distance).
set -euo pipefail
old=$1
new=$2
work=${3:-$(mktemp -d)}
mkdir -p "$work"

jobs=(
  "sat-7|plan --target builtin:satellite --leaf 0.02 --metric 1,2,3,4,5,6,7 --rolls 3"
  "sat-sparse|plan --target builtin:satellite --leaf 0.02 --metric 7,2 --layout sparse"
  "sat-simple|plan --target builtin:satellite --leaf 0.02 --gripper simple --metric 1,5,7 --standoff 0.004"
  "box-dense|plan --target builtin:box:0.3x0.2x0.1 --metric 1,2,3,4,5,6,7 --layout dense --top 25"
  "box-sparse|plan --target builtin:box:0.3x0.2x0.1 --metric 3,7 --layout sparse"
  "box-ref|plan --target builtin:box --metric 7 --backend reference"
  "cyl|plan --target builtin:cylinder:0.05:0.2 --metric 1,2,3,4,5,6,7 --rolls 6 --nms-radius 0.01"
  "sphere|plan --target builtin:sphere:0.08 --metric 2,6,7 --gripper yumi --roi -1 -1 0 1 1 1"
  "boom|plan --target builtin:boom-array:4:1:0.3 --leaf 0.02 --metric 4,6,7"
  "boom-dense|plan --target builtin:boom-array:4:1:0.3 --leaf 0.02 --metric 7 --layout dense"
  "local|local --target builtin:box --metric 1,7 --at 0.145 -0.005 -0.005"
)

strip_json() {  # grasps.json without the run's own description
  python3 -c 'import json,sys
d=json.load(open(sys.argv[1]))
for k in ("engine","run","seconds"): d.pop(k,None)
for key in filter(None, sys.argv[2].split(",")):
    head, _, rest = key.partition(".")
    if head == "grasps" and rest:
        for g in d.get("grasps", []): g.pop(rest, None)
    elif rest: d.get(head, {}).pop(rest, None)
    else: d.pop(head, None)
print(json.dumps(d,sort_keys=True))' "$1" "${COMPARE_IGNORE:-}"
}

status=0
for j in "${jobs[@]}"; do
  name=${j%%|*}
  args=${j#*|}
  for side in old new; do
    bin=$old
    [ "$side" = new ] && bin=$new
    rm -rf "$work/$side/$name"
    # shellcheck disable=SC2086
    "$bin" $args --threads 2 --quiet --out "$work/$side/$name" >/dev/null
  done
  n=0
  while IFS= read -r f; do
    rel=${f#"$work/old/$name/"}
    g="$work/new/$name/$rel"
    n=$((n + 1))
    if [ ! -f "$g" ]; then
      echo "compare-outputs: $name/$rel: missing in the new run"; status=1; continue
    fi
    case "$rel" in
      *grasps.json)
        if ! cmp -s <(strip_json "$f") <(strip_json "$g"); then echo "compare-outputs: $name/$rel differs"; status=1; fi ;;
      *)
        if ! cmp -s "$f" "$g"; then echo "compare-outputs: $name/$rel differs"; status=1; fi ;;
    esac
  done < <(find "$work/old/$name" -type f \( -name map.ply -o -name grasps.json \) | sort)
  echo "compare-outputs: $name: $n files compared"
done
[ $status -eq 0 ] && echo "compare-outputs: all identical"
exit $status
