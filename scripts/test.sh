#!/usr/bin/env bash
# One command from a fresh Debian 12 machine: install, build, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir "${GRASPMAP_BUILD_DIR:-build}" --output-on-failure --parallel "$(nproc)" --timeout 900
