#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang, -DWHEELINS_FUZZ=ON) into
# build/fuzz, with only the libraries they need, and runs each target's
# short ctest run (label fuzz: WHEELINS_FUZZ_SHORT_RUNS inputs from the
# committed corpus tests/fuzz_corpus/<target>/). docs/fuzzing.md has the long
# runs. Used by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh clang libclang-rt-14-dev
BUILD_DIR=${FUZZ_BUILD_DIR:-build/fuzz}
JOBS=${WHEELINS_JOBS:-$(nproc)}
LAUNCHER=()
if command -v ccache > /dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$BUILD_DIR" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DWHEELINS_FUZZ=ON \
  -DWHEELINS_BUILD_TESTS=OFF -DWHEELINS_BUILD_APPS=OFF -DWHEELINS_BUILD_BENCHMARKS=OFF \
  "${LAUNCHER[@]}" > /dev/null
cmake --build "$BUILD_DIR" -j"$JOBS" --target wheelins_fuzz_all
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS" -L fuzz "$@"
