#!/usr/bin/env bash
# One command from a fresh Debian 12 machine: install the dependencies,
# build, run every test under ctest. Used as is by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build/release}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"${WHEELINS_JOBS:-$(nproc)}" --timeout 600
