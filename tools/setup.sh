#!/usr/bin/env bash
# Installs the Debian 12 packages mbemu needs (only the missing ones), then configures and builds.
# Idempotent and non-interactive.
# Usage: tools/setup.sh [--werror] [--sanitize] [--build-dir DIR] [--deps-only]
# --deps-only: install the packages and stop (tools/fuzz.sh configures its own build).
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=build
cmake_args=()
deps_only=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --werror) cmake_args+=(-DMBEMU_WERROR=ON) ;;
    --sanitize) cmake_args+=(-DMBEMU_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo) ;;
    --build-dir) build_dir="$2"; shift ;;
    --deps-only) deps_only=1 ;;
    *) echo "setup.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

packages=(
  g++ cmake ninja-build ccache pkg-config
  libeigen3-dev libgdal-dev libgeographiclib-dev libnanoflann-dev
  libyaml-cpp-dev libboost-dev libmodbus-dev catch2
  socat iproute2 zlib1g-dev
  libassimp-dev  # object meshes on the seabed (OBJ, STL, PLY, glTF)
  nlohmann-json3-dev  # the web console's JSON (src/web)
  chromium npm        # the web console's browser tests (tests/web: puppeteer-core drives chromium)
  libembree-dev  # the `embree` tracing method (src/core/embree_tracer.*), optional in CMake
  dpkg-dev file  # cpack's .deb: dpkg-shlibdeps finds its Depends (test install_deb, docs/install.md)
  python3-bs4  # Sound Speed Manager's library imports it (tests ssm_*; its other packages: run.sh)
  # kmall.py and pyread7k (../shared/tools/{kmall,pyread7k}/deps.txt; tests interop_kmall_py,
  # interop_pyread7k): installed here so that no test spends its timeout in apt-get.
  python3-numpy python3-pandas python3-pyproj python3-scipy python3-geopy python3-psutil
)
# A package whose command may come from another package: Node.js's own builds (nodejs from
# NodeSource) carry npm and conflict with Debian's npm, so npm counts as present when its command is.
declare -A command_of=([npm]=npm)
missing=()
for p in "${packages[@]}"; do
  if [[ -n ${command_of[$p]:-} ]] && command -v "${command_of[$p]}" > /dev/null; then continue; fi
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}"
fi

[[ $deps_only -eq 1 ]] && exit 0

jobs=$(nproc)
cmake -S . -B "$build_dir" -G Ninja "${cmake_args[@]}"
cmake --build "$build_dir" -j "$jobs"
