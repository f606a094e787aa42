#!/usr/bin/env bash
# Sets up a fresh Debian machine for hofa and builds it into build/.
# Installs only the Debian packages that are missing (apt-get, as root); downloads nothing else.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(g++ cmake ninja-build pkg-config libginac-dev libeigen3-dev libgtest-dev
          libyaml-cpp-dev libcli11-dev libbenchmark-dev libssl-dev gnuplot-nox
          clang gcc-arm-none-eabi libnewlib-arm-none-eabi
          pybind11-dev python3-dev python3-numpy python3-pytest python3-scipy python3-matplotlib
          python3-distributed libmujoco-dev libqhull-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing packages: ${missing[*]}; run as root or: sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)"

# The Python package into /usr/bin/python3's site directory (as root; else PYTHONPATH=build/python).
if [ "$(id -u)" -eq 0 ]; then
  cmake --install build --component python >/dev/null
else
  echo "setup: not root, so the Python package is not installed: use PYTHONPATH=$PWD/build/python" >&2
fi
