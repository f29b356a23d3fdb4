#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The main job: set up, then render the real CT head to a PNG and say what the render did.
#   scripts/render-ct-head.sh [OUTPUT.png] [orc-render options...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh"
data=${OCTREERAYCAST_DATA_DIR:-$HOME/.cache/octreeraycast}
out=${1:-$here/cthead.png}
shift || true
"${BUILD_DIR:-$here/build}/bin/orc-render" "$data/cthead.vti" "$out" --preset ct-skin-bone --shade \
  --azimuth 30 --elevation 10 --zoom 1.5 \
  --stats "${out%.png}.json" "$@"
echo "statistics in ${out%.png}.json"
