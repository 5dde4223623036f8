#!/usr/bin/env bash
# Configures and builds graspmap in Release into ./build (or $GRASPMAP_BUILD_DIR).
# Arguments go to the cmake configure step. GRASPMAP_BUILD_TARGETS names the
# targets to build, space separated (default: all of them, tests included);
# `graspmap` is the command and every plugin module it loads at run time
# (apps/CMakeLists.txt makes it depend on them).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${GRASPMAP_BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
targets=()
for t in ${GRASPMAP_BUILD_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$BUILD_DIR" --parallel "$(nproc)" "${targets[@]}"
