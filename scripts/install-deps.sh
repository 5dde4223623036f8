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
  libassimp-dev        # mesh reader: OBJ/STL/PLY/OFF/glTF loading
  libembree-dev        # mesh voxeliser: Embree 3 parity rays for inside/outside
  libpcl-dev           # cloud reader: PCD/PLY, outlier removal, ICP
  libmujoco-dev        # capture trials (engine/sim): MuJoCo 2.2
  libopenmpi-dev openmpi-bin  # plan --backend mpi: the surface voxels split across ranks and machines
  libqhull-dev         # the wrench metric (id 8): convex hulls of contact wrenches (Qhull)
)

# Pictures, the viewer and depth images (exporter plugins, `graspmap depthmap`):
PACKAGES+=(
  libpng-dev           # map*.png pictures and the depth/mask .png images (libpng)
  libfreetype-dev fonts-dejavu-core  # the pictures' text: title line and colour-bar scale (DejaVu Sans)
  chromium             # the map.html test in headless Chromium (WebGL through SwiftShader, no GPU)
)
# npm fetches three.js (inlined into map.html) and playwright-core (the viewer
# test) when CMake configures. Debian's nodejs + npm, unless a node with npm is
# already installed (NodeSource's nodejs bundles npm and conflicts with Debian's).
command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm)

# The Python module (python/, docs/python.md) and its tests and example:
PACKAGES+=(
  python3-dev pybind11-dev python3-numpy  # the module: headers, bindings, arrays
  python3-pytest python3-matplotlib       # its tests (ctest python_module) and docs/examples/plan_satellite.py
  python3-setuptools python3-pip python3-venv  # pip install --no-build-isolation . into a venv
)

# Fuzzing and sanitizers (tests/fuzz, scripts/fuzz.sh, scripts/sanitize.sh):
PACKAGES+=(
  clang                # the libFuzzer targets are built with clang (14 on Debian 12)
  libclang-rt-14-dev   # libFuzzer and clang's ASan/UBSan runtimes (GCC's ASan/UBSan come with g++)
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
