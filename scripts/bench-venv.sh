#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# Make (once) the benchmark venv: the PyPI vtk wheel for VTK's own mappers, numpy, scipy, matplotlib.
# Prints the venv's python. With --check, makes nothing (no network): fails if the venv is not there.
set -euo pipefail
data=${OCTREERAYCAST_DATA_DIR:-$HOME/.cache/octreeraycast}
venv=${OCTREERAYCAST_BENCH_VENV:-$data/bench-venv}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import vtk, numpy, scipy, matplotlib" 2>/dev/null; then
  if [ "${1:-}" = "--check" ]; then
    echo "[benchmark] no benchmark venv at $venv: scripts/setup.sh --paraview (or scripts/bench-venv.sh) makes it" >&2
    exit 1
  fi
  echo "[benchmark] making $venv (PyPI vtk, numpy, scipy, matplotlib)" >&2
  rm -rf "$venv"
  if ! python3 -m venv "$venv" >&2; then # Debian's own python3 needs python3-venv for this
    sudo=; [ "$(id -u)" -eq 0 ] || sudo=sudo
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq python3-venv >/dev/null
    python3 -m venv "$venv" >&2
  fi
  "$venv/bin/pip" install -q vtk numpy scipy matplotlib >&2
fi
echo "$venv/bin/python"
