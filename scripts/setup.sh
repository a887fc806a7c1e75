#!/usr/bin/env bash
# Installs every dependency of grasplmi from Debian packages, then configures
# and builds it in Release under build/. Idempotent: a second run only rebuilds
# what changed. Needs root (or sudo) for apt-get; nothing else is downloaded.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config   # compiler and build system
  libeigen3-dev                      # linear algebra
  nlohmann-json3-dev                 # problem files and results (JSON)
  libcli11-dev                       # command-line parsing
  liburdfdom-dev liborocos-kdl-dev   # hands from URDF: parsing, kinematics and dynamics
  libgtest-dev                       # unit tests
  libbenchmark-dev                   # benchmarks
  libsdp-dev                         # CSDP: reference SDP solver for cross-checks
  python3 python3-numpy              # spec checker and scripts
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi

build_dir=${GRASPLMI_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release ${GRASPLMI_CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$(nproc)"
