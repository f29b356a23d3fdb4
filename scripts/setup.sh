#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# Set up everything OctreeRayCast needs on a Debian 12 machine, then build it and fetch the data.
# Idempotent: packages already installed, an up-to-date build and fetched volumes cost seconds.
#
#   scripts/setup.sh              install packages, configure + build ./build, fetch data
#   scripts/setup.sh --paraview   the same, and the ParaView plugin tree ./build-paraview
#   scripts/setup.sh --fuzz       the same, and clang with libFuzzer (for scripts/fuzz.sh)
#   scripts/setup.sh --serial     the same, and ./build-serial: the project built without MPI
#                                 (-DOCTREERAYCAST_USE_MPI=OFF: the serial caster, its tools and tests)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BUILD_DIR:-$here/build}
paraview_dir=${PARAVIEW_BUILD_DIR:-$here/build-paraview}
serial_dir=${SERIAL_BUILD_DIR:-$here/build-serial}
data=${OCTREERAYCAST_DATA_DIR:-$HOME/.cache/octreeraycast}
with_paraview=0 with_fuzz=0 with_serial=0
for a in "$@"; do
  case $a in
    --paraview) with_paraview=1 ;;
    --fuzz) with_fuzz=1 ;;
    --serial) with_serial=1 ;;
    *) echo "setup.sh: unknown option $a (--paraview, --fuzz, --serial)" >&2; exit 2 ;;
  esac
done
sudo=; [ "$(id -u)" -eq 0 ] || sudo=sudo

missing() { # the packages of "$@" not installed
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}
updated=0
install() { # apt-get install [options] packages..., only what is missing
  local options=() packages=()
  for a in "$@"; do case $a in -*) options+=("$a") ;; *) packages+=("$a") ;; esac; done
  mapfile -t packages < <(missing "${packages[@]}")
  ((${#packages[@]})) || return 0
  echo "[setup] installing: ${packages[*]}" >&2
  ((updated)) || { $sudo apt-get update -qq; updated=1; }
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${options[@]}" "${packages[@]}" >/dev/null
}

install cmake g++ make ninja-build pkg-config libvtk9-dev python3-vtk9 python3-numpy \
        libopenmpi-dev openmpi-bin python3-mpi4py libgtest-dev libhwy-dev libembree-dev xvfb xauth
install iproute2 # ip and tc: the emulated cluster network (scripts/emulated-cluster.sh)
install binutils # objdump: the test build.hot_path_calls reads the march's disassembly
command -v npm >/dev/null 2>&1 || install npm   # fetches the vtk.js volumes
if ((with_fuzz)); then install clang libclang-rt-14-dev; fi # libFuzzer

if [ ! -f "$build_dir/build.ninja" ]; then
  echo "[setup] configuring $build_dir" >&2
  cmake -S "$here" -B "$build_dir" -G Ninja -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
fi
# A build's log is shown only when it says something (warnings) or fails; a failed build fails set-up.
show_build_log() { # show_build_log LOG STATUS: print what matters of LOG, return STATUS
  grep -v '^\[' "$1" | grep -v '^ninja: no work' >&2 || true
  rm -f "$1"
  return "$2"
}
echo "[setup] building $build_dir" >&2
log=$(mktemp); status=0
cmake --build "$build_dir" -- -j"$(nproc)" >"$log" 2>&1 || status=$?
show_build_log "$log" $status || { echo "[setup] the build of $build_dir failed" >&2; exit 1; }
test -x "$build_dir/bin/orc-render"

if ((with_serial)); then
  # Without MPI: what a VTK without ParallelMPI, or a user who wants no MPI, builds. One SIMD set
  # besides the emulated one, AVX2, which every x86-64 machine of CI has (./build holds every set to
  # one image).
  if [ ! -f "$serial_dir/build.ninja" ]; then
    echo "[setup] configuring $serial_dir" >&2
    cmake -S "$here" -B "$serial_dir" -G Ninja -DOCTREERAYCAST_USE_MPI=OFF -DPython3_EXECUTABLE=/usr/bin/python3 \
      -DOCTREERAYCAST_DISABLED_SIMD_TARGETS="HWY_AVX3_DL|HWY_AVX3|HWY_SSE4|HWY_SSSE3" >/dev/null
  fi
  echo "[setup] building $serial_dir" >&2
  log=$(mktemp); status=0
  cmake --build "$serial_dir" -- -j"$(nproc)" >"$log" 2>&1 || status=$?
  show_build_log "$log" $status || { echo "[setup] the build of $serial_dir failed" >&2; exit 1; }
fi

/usr/bin/python3 "$here/Data/fetch_data.py" >/dev/null

if ((with_paraview)); then
  # The tests' set-up: the benchmark venv too (PyPI), so that ctest itself needs no network.
  "$here/scripts/bench-venv.sh" >/dev/null
fi

if ((with_paraview)); then
  # ParaView 5.11 without its Python package: python3-paraview conflicts with python3-vtk9. It is
  # unpacked into the data folder instead, laid over /usr in a private mount namespace while the
  # plugin tree configures and builds, and given to pvbatch/paraview through PYTHONPATH.
  install --no-install-recommends paraview paraview-dev xvfb xauth
  pvpython_root=$data/python3-paraview
  if [ ! -d "$pvpython_root/usr/lib/python3/dist-packages/paraview" ]; then
    echo "[setup] unpacking python3-paraview into $pvpython_root" >&2
    work=$(mktemp -d)
    (cd "$work" && { apt-get download python3-paraview >/dev/null 2>&1 ||
                     { $sudo apt-get update -qq && apt-get download python3-paraview >/dev/null; }; })
    rm -rf "$pvpython_root"
    dpkg-deb -x "$work"/python3-paraview_*.deb "$pvpython_root"
    rm -rf "$work"
  fi
  in_paraview_usr() {
    $sudo unshare -m sh -c "mount -t overlay overlay -o lowerdir=$pvpython_root/usr:/usr /usr && $*"
  }
  if [ ! -f "$paraview_dir/build.ninja" ]; then
    echo "[setup] configuring $paraview_dir" >&2
    in_paraview_usr "cmake -S '$here' -B '$paraview_dir' -G Ninja -DOCTREERAYCAST_BUILD_PARAVIEW_PLUGIN=ON \
      -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null"
  fi
  echo "[setup] building $paraview_dir" >&2
  log=$(mktemp); status=0
  in_paraview_usr "cmake --build '$paraview_dir' -- -j$(nproc) >'$log' 2>&1" || status=$?
  show_build_log "$log" $status || { echo "[setup] the build of $paraview_dir failed" >&2; exit 1; }
  test -f "$paraview_dir/lib/paraview-plugins/OctreeRayCast/OctreeRayCast.so"
fi
