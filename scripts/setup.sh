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
  libsimdjson-dev                    # problem files read fast (batch's lines)
  libcli11-dev                       # command-line parsing
  liburdfdom-dev liborocos-kdl-dev   # hands from URDF: parsing, kinematics and dynamics
  libgtest-dev                       # unit tests
  clang libfuzzer-14-dev             # the fuzz targets (fuzz/)
  libbenchmark-dev                   # benchmarks
  valgrind                           # instruction counts (bench/instructions.sh)
  libsdp-dev                         # CSDP: reference SDP solver for cross-checks
  libdsdp-dev                        # DSDP: a second SDP solver for the benchmarks
  libglpk-dev                        # GLPK: reference LP solver for the linearized cones
  python3 python3-numpy              # the result checker and scripts
  python3-cvxopt                     # independent answers for the corpus of hard instances (generate.py)
  python3-dev pybind11-dev           # the Python module
  python3-pytest python3-matplotlib  # its tests, and the pictures
  python3-torch                      # grasplmi.torch: the margins as autograd functions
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

# Make the module importable by Debian's Python from anywhere: a .pth file in
# its site directory naming build/python (the module stays in the build).
python=/usr/bin/python3
site_dir=$("$python" -c 'import site; print(site.getsitepackages()[0])')
pth_line="$(cd "$build_dir" && pwd)/python"
if [ "$(cat "$site_dir/grasplmi.pth" 2>/dev/null)" != "$pth_line" ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && [ ! -w "$site_dir" ] && SUDO="sudo"
  $SUDO mkdir -p "$site_dir"
  echo "$pth_line" | $SUDO tee "$site_dir/grasplmi.pth" > /dev/null
  echo "Python: $site_dir/grasplmi.pth -> $pth_line"
fi
