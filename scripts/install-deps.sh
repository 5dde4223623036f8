#!/usr/bin/env bash
# Installs every Debian 12 package graspmap needs to build and test.
# Idempotent, no prompts; run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev        # normals: 3x3 symmetric eigen-decomposition
  liboctomap-dev       # .bt/.ot readers and the map.ot exporter (the real OctoMap)
  libcli11-dev         # the command line
  nlohmann-json3-dev   # grasps.json and gripper files
  libssl-dev           # SHA-256 of the input, written into grasps.json
  libgtest-dev libgmock-dev  # the test suite
  libbenchmark-dev     # bench/ micro-benchmarks
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
