#!/usr/bin/env bash
# Set up everything OctreeRayCast needs on a Debian 12 machine, then build it and fetch the data.
# Idempotent: packages already installed, an up-to-date build and fetched volumes cost seconds.
#
#   scripts/setup.sh            install packages, configure + build ./build, fetch data
#   BUILD_DIR=... scripts/setup.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BUILD_DIR:-$here/build}

packages=(cmake g++ make ninja-build pkg-config
          libvtk9-dev python3-vtk9 python3-numpy
          libopenmpi-dev openmpi-bin python3-mpi4py libgtest-dev)
command -v npm >/dev/null 2>&1 || packages+=(npm)   # fetches the vtk.js volumes

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=; [ "$(id -u)" -eq 0 ] || sudo=sudo
  echo "[setup] installing: ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

if [ ! -f "$build_dir/build.ninja" ]; then
  echo "[setup] configuring $build_dir" >&2
  cmake -S "$here" -B "$build_dir" -G Ninja -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
fi
echo "[setup] building" >&2
cmake --build "$build_dir" -- -j"$(nproc)" | grep -v '^\[' || true
test -x "$build_dir/bin/orc-render"

/usr/bin/python3 "$here/Data/fetch_data.py" >/dev/null
