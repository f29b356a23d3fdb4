#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# Fuzz what reads bytes from outside: the shared buffer's message decoder, the transfer-function JSON
# parser and the preset loader, with libFuzzer under AddressSanitizer + UndefinedBehaviorSanitizer,
# in a clang tree of their own (build-fuzz). Each target starts from its committed seed corpus
# (Testing/Fuzz/corpus/TARGET) and runs SECONDS; inputs it finds go to build-fuzz/corpus/TARGET and
# a crash to build-fuzz/crash-*. Non-zero exit if any target finds a crash, a leak or a failed check.
#   scripts/fuzz.sh            60 s per target
#   scripts/fuzz.sh 30         30 s per target (what CI runs)
#   scripts/fuzz.sh 3600       an hour per target: the longer run, before a release
#   scripts/fuzz.sh 60 TARGET  one target
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
targets=${2:-fuzz_exchange_message fuzz_transfer_function_file fuzz_preset}
"$here/scripts/setup.sh" --fuzz >/dev/null # packages (clang, libFuzzer) and the standard tree
tree=${FUZZ_BUILD_DIR:-$here/build-fuzz}
# The project's code is instrumented for coverage and the sanitizers; each target adds libFuzzer's main.
# No fuzzed input reaches the SIMD classifier, so only its emulated instruction set is compiled.
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
if [ ! -f "$tree/build.ninja" ]; then
  cmake -S "$here" -B "$tree" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DOCTREERAYCAST_WRAP_PYTHON=OFF -DBUILD_TESTING=OFF -DOCTREERAYCAST_FUZZ=ON \
    -DOCTREERAYCAST_DISABLED_SIMD_TARGETS="HWY_AVX3_DL|HWY_AVX3|HWY_AVX2|HWY_SSE4|HWY_SSSE3" \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
    -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
fi
log=$tree/build.log
# shellcheck disable=SC2086
cmake --build "$tree" --target $targets -- -j"$(nproc)" >"$log" 2>&1 ||
  { cat "$log" >&2; echo "fuzz.sh: build failed" >&2; exit 1; }

export ASAN_OPTIONS=abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for target in $targets; do
  found=$tree/corpus/$target
  mkdir -p "$found"
  echo "[fuzz] $target for ${seconds} s" >&2
  if ! (cd "$tree" && "$tree/bin/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
        -print_final_stats=1 "$found" "$here/Testing/Fuzz/corpus/$target" >"$tree/$target.log" 2>&1); then
    tail -n 60 "$tree/$target.log" >&2
    echo "fuzz.sh: $target failed (log: $tree/$target.log)" >&2
    status=1
  else
    grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$tree/$target.log" | tail -n 2 >&2 || true
  fi
done
exit $status
