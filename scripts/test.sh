#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# Set up the trees, then run every test: ctest in ./build, in ./build-serial (the project without
# MPI) and in ./build-paraview. Exits non-zero if any test fails.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh" --paraview --serial
status=0
(cd "${BUILD_DIR:-$here/build}" && ctest --output-on-failure -j2 "$@") || status=1
(cd "${SERIAL_BUILD_DIR:-$here/build-serial}" && ctest --output-on-failure -j2 "$@") || status=1
(cd "${PARAVIEW_BUILD_DIR:-$here/build-paraview}" && ctest --output-on-failure "$@") || status=1
exit $status
