#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# ctest: the benchmark harness, once, tiny (64x64, few settings), to prove that it works end to end.
#   run_quick.sh ORC_RENDER MPIEXEC DATA_DIR OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
python=$("$here/../../scripts/bench-venv.sh" --check) # set-up made it: the test needs no network
rm -rf "$4"
cd "$here"
VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow "$python" orc_benchmark.py --quick \
  --orc-render "$1" --mpiexec "$2" --data "$3" --out "$4"
for section in "Targets" "Same step" "Same error" "Set-up costs" "Speed against error" "Table 1" "Tables 2 and 3" "Tables 4 and 5" "Pixel order" "Worst case" "Shading" "over the emulated network"; do
  grep -q "$section" "$4/README.md" || { echo "report lacks '$section'" >&2; exit 1; }
done
test -s "$4/speed_error.png" && test -s "$4/results.json"
echo "benchmark report in $4/README.md"
