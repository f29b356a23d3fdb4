#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The benchmarks: OctreeRayCast beside VTK's FixedPoint and GPU (llvmpipe) mappers, and the paper's
# tables. Sets up the project, a venv with the PyPI vtk wheel, numpy, scipy and matplotlib, and writes
# the report to docs/benchmarks (or the folder given). --quick: a tiny run that proves the harness.
#   scripts/benchmark.sh [--quick] [--out DIR] [--size 512] [--repeats 5] [--threads 2]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh"
data=${OCTREERAYCAST_DATA_DIR:-$HOME/.cache/octreeraycast}
python=$("$here/scripts/bench-venv.sh")
out=$here/docs/benchmarks
args=()
while (($#)); do
  case $1 in
    --out) out=$2; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
export VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow LP_NUM_THREADS=${LP_NUM_THREADS:-2}
cd "$here/Testing/Benchmarks"
exec "$python" orc_benchmark.py --orc-render "${BUILD_DIR:-$here/build}/bin/orc-render" \
  --mpiexec "$(command -v mpiexec)" --data "$data" --out "$out" "${args[@]}"
