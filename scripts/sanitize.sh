#!/usr/bin/env bash
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The C++ and MPI tests under a sanitizer, in a tree of their own; non-zero exit if a test fails or a
# sanitizer reports anything.
#   scripts/sanitize.sh address    AddressSanitizer + UndefinedBehaviorSanitizer: every C++ test (the
#                                  GoogleTest suites, the volume mapper under Xvfb, 2, 3 and 8 MPI ranks)
#   scripts/sanitize.sh thread     ThreadSanitizer: the threaded tests, on vtkSMPTools' STDThread backend
# Python-driven tests are left out: they would need the sanitizer's runtime preloaded into Python.
# Nothing of the project's is suppressed. Open MPI's and VTK's own allocations are not leak-checked
# (detect_leaks=0). scripts/tsan.supp holds no entries: any ever needed may name only code outside the
# project (Open MPI, VTK, TBB).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
kind=${1:?usage: sanitize.sh address|thread}
"$here/scripts/setup.sh" >/dev/null # packages and data
case $kind in
  # -O1 for AddressSanitizer, as its documentation advises: the tree compiles in about half the time of
  # -O2 (its SIMD classifier alone took 280 s of a CI run's 560 s build), for tests a little slower.
  address) flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"; opt=-O1 ;;
  thread) flags="-fsanitize=thread"; opt=-O2 ;;
  *) echo "sanitize.sh: unknown sanitizer $kind (address or thread)" >&2; exit 2 ;;
esac
tree=${SANITIZE_BUILD_DIR:-$here/build-$kind}
if [ ! -f "$tree/build.ninja" ]; then
  # One SIMD instruction set besides the emulated one: the classifier's lanes are checked on AVX2, which
  # every x86-64 machine of this project's CI has (Intel's and AMD's alike), and the build takes minutes
  # less. scripts/test.sh's tree holds every set to the same image.
  # -g1: line tables, what a sanitizer's report names, for a fifth less compile time than -g.
  cmake -S "$here" -B "$tree" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOCTREERAYCAST_WRAP_PYTHON=OFF \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$opt -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$opt -g1 -DNDEBUG" \
    -DOCTREERAYCAST_DISABLED_SIMD_TARGETS="HWY_AVX3_DL|HWY_AVX3|HWY_SSE4|HWY_SSSE3" \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" >/dev/null
fi
# The thread tree builds only the suite whose tests it runs.
targets=()
[ "$kind" = thread ] && targets=(--target OctreeRayCastTests)
log=$tree/build.log
cmake --build "$tree" "${targets[@]}" -- -j"$(nproc)" >"$log" 2>&1 ||
  { cat "$log" >&2; echo "sanitize.sh: build failed" >&2; exit 1; }

export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$here/scripts/tsan.supp"
cd "$tree"
if [ "$kind" = address ]; then
  # The distributed suite on 2, 3 and 8 ranks: 4 is left out for time (50 s under the sanitizers);
  # scripts/test.sh's tree runs it.
  exec ctest --output-on-failure -j2 -E "^(python|orc-render|viewers|example|mpi.programs|install|benchmark|mpi.distributed.4$)"
else
  # The threaded tests: threads, pixel orders and tasks on every backend, and the shaded head on 2 threads.
  export VTK_SMP_BACKEND_IN_USE=STDThread
  exec ctest --output-on-failure -R "ImageIndependentOfThreadsOrderAndTasks|ShadedCTHead|ProjectionsOfTheCTHead|Progress|MaximumError.SameImage"
fi
