#!/usr/bin/env bash
# Set up, then run every test (ctest). Exits non-zero if any test fails.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh"
cd "${BUILD_DIR:-$here/build}"
ctest --output-on-failure -j2 "$@"
