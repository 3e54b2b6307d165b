#!/usr/bin/env bash
# Installs the Debian 12 packages hybridnav needs (run as root; skips what is
# already installed), then configures and builds into build/.
#   scripts/setup.sh [extra cmake arguments]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ccache pkg-config
          libeigen3-dev libgeographiclib-dev libyaml-cpp-dev
          catch2 libbenchmark-dev
          libopencv-dev libvtk9-dev libosmesa6-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
          python3 gdal-bin
          libopenmpi-dev openmpi-bin  # optional: montecarlo, eval-detector and tune over MPI ranks
          clang libclang-rt-14-dev)  # libFuzzer and the clang sanitizer runtimes (scripts/fuzz.sh)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# The same configuration as scripts/test.sh (warnings as errors), so that the
# tests do not rebuild the tree; pass -DHYBRIDNAV_WERROR=OFF to build anyway.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DHYBRIDNAV_WERROR=ON "$@" >/dev/null
cmake --build build -j"$(nproc)"
