#!/usr/bin/env bash
# Builds wheelins with AddressSanitizer + UndefinedBehaviorSanitizer into
# build/asan (RelWithDebInfo at -O1, every report fatal) and runs the whole
# ctest suite there (docs/fuzzing.md). Used by .ci/run after the README's test
# command. Extra arguments go to ctest (e.g. -R test_io, -LE long).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
BUILD_DIR=${ASAN_BUILD_DIR:-build/asan}
JOBS=${WHEELINS_JOBS:-$(nproc)}
LAUNCHER=()
if command -v ccache > /dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DWHEELINS_SANITIZE=address,undefined -DWHEELINS_BUILD_BENCHMARKS=OFF \
  "${LAUNCHER[@]}" > /dev/null
cmake --build "$BUILD_DIR" -j"$JOBS"
# Every report stops the process with a non-zero exit; the tests that run the
# apps as child processes inherit these.
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS" --timeout 1500 "$@"
