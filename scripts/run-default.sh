#!/usr/bin/env bash
# One command from a fresh Debian 12 machine: install, build, and map the
# built-in satellite with the default gripper and metric into ./graspmap-out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# Only the command and the plugin modules it loads (not the tests or the
# benchmarks: scripts/test.sh builds everything).
GRASPMAP_BUILD_TARGETS=graspmap bash scripts/build.sh
./build/bin/graspmap plan --target builtin:satellite --out graspmap-out "$@"
