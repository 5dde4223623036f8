#!/bin/sh
# map.html in headless Chromium: the page of the built-in target's map loads
# offline, shows the right numbers of voxels and grasps, the threshold slider
# and a voxel pick work, and a screenshot is not blank; then a calibrated
# run's page shows p_success and colours by it; then a large map (a box at a
# fine leaf, about 0.9 M candidates) decodes to map.ply's values; then a run
# with an approach corridor and both filters shows each layer's data as
# map.ply and grasps.json have them, and a route's page (route.html) its
# grasps as route.json has them.
# Usage: test_viewer.sh GRASPMAP_EXE PLAYWRIGHT_PREFIX
# Exits 77 (skipped) when chromium, node or playwright-core is missing.
set -eu
exe=$1
pw=$2
here=$(cd "$(dirname "$0")" && pwd)
chrome=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chrome" ]; then
  echo "SKIP: chromium is not installed (scripts/install-deps.sh installs Debian's chromium)"
  exit 77
fi
if ! command -v node >/dev/null; then
  echo "SKIP: node is not installed (scripts/install-deps.sh installs nodejs and npm)"
  exit 77
fi
if [ ! -d "$pw/node_modules/playwright-core" ]; then
  echo "SKIP: playwright-core is not in $pw (fetched with npm when CMake configures; was npm offline?)"
  exit 77
fi
out=$(mktemp -d /tmp/graspmap_viewer_XXXXXX)
trap 'rm -rf "$out"' EXIT
"$exe" plan --target builtin:satellite --leaf 0.02 --gripper simple --threads 2 --formats ply,json,html \
  --out "$out" --quiet
NODE_PATH="$pw/node_modules" CHROMIUM="$chrome" node "$here/viewer_check.js" "$out/map.html" "$out/map.ply" \
  "$out/grasps.json" "${GRASPMAP_VIEWER_SHOT:-$out/screenshot.png}"
# A route across that map, corner to corner of the bus, in route.html.
"$exe" route --from "$out" --start 0.5 -0.5 -0.6 --goal -0.5 0.5 0.6 --step-max 0.3 --out "$out/route" --quiet
NODE_PATH="$pw/node_modules" CHROMIUM="$chrome" node "$here/route_check.js" "$out/route/route.html" \
  "$out/route/route.json" "$out/map.ply"
# The same checks on a calibrated run (plan --calibration), from two trials,
# with a fragile corner (grey voxels).
printf '%s' '{"format_version": 1, "gripper": {"name": "simple"}, "protocol": {}, "trials": [
  {"scores": {"superimposition+coplanarity": 0.2}, "success": false},
  {"scores": {"superimposition+coplanarity": 0.7}, "success": true}]}' >"$out/trials.json"
"$exe" calibrate "$out/trials.json" -o "$out/cal.json" --quiet
"$exe" plan --target builtin:box --gripper simple --threads 2 --formats ply,json,html --calibration "$out/cal.json" \
  --fragile box:0,0,0,1,1,1 --out "$out/cal" --quiet
NODE_PATH="$pw/node_modules" CHROMIUM="$chrome" node "$here/viewer_check.js" "$out/cal/map.html" "$out/cal/map.ply" \
  "$out/cal/grasps.json" "$out/cal/screenshot.png"
# A large map: about 235 000 surface voxels, 4 rolls.
"$exe" plan --target builtin:box:1x0.8x0.6 --leaf 0.004 --gripper simple --threads 2 --formats ply,json,html \
  --out "$out/large" --quiet
NODE_PATH="$pw/node_modules" CHROMIUM="$chrome" node "$here/viewer_check.js" "$out/large/map.html" "$out/large/map.ply" \
  "$out/large/grasps.json" "$out/large/screenshot.png"
# The corridor and both filters, on the satellite.
"$exe" plan --target builtin:satellite --leaf 0.02 --gripper simple --threads 2 --formats ply,json,html \
  --approach-clearance 0.3 --approach-cone 0 0 -1 120 --reach 0 0 0 1.2 --out "$out/reach" --quiet
NODE_PATH="$pw/node_modules" CHROMIUM="$chrome" node "$here/viewer_check.js" "$out/reach/map.html" "$out/reach/map.ply" \
  "$out/reach/grasps.json" "$out/reach/screenshot.png"
