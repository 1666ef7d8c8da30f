#!/usr/bin/env bash
# The main job, one command from a fresh Debian 12 machine (README "Quick
# start"): install the dependencies, build the apps, and run the default
# comparison (config/compare.yaml) with Snakemake: the simulated smoke and
# robot-track1 datasets (generated on the way, several seeds), the Wheel-INS
# EKF, the ODO/INS baseline, the sliding-window smoother and the batch
# smoother; scored against truth. Writes out/compare/ (results.csv/.json/.md,
# comparison.csv, plots/*.png, index.html; docs/workflow.md) and prints the
# table. A failed estimator run is listed by name with its log; the others
# finish and the report is written all the same (exit status 1 then). The
# last line is the job's wall time: all of it, and its install + build and
# comparison parts (the README's "How long it takes").
#
# Environment: BUILD_DIR (default build/release), WHEELINS_JOBS (cores,
# default all), WHEELINS_MANIFEST (default config/compare.yaml),
# WHEELINS_OUT (default out/compare).
set -euo pipefail
cd "$(dirname "$0")/.."
job_start=$(date +%s)
scripts/install_deps.sh
BUILD_DIR=${BUILD_DIR:-build/release}
JOBS=${WHEELINS_JOBS:-$(nproc)}
MANIFEST=${WHEELINS_MANIFEST:-config/compare.yaml}
OUT=${WHEELINS_OUT:-out/compare}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$BUILD_DIR" -j"$JOBS" --target wheelins_run wheelins_simulate wheelins_score

start=$(date +%s)
rc=0
snakemake -s workflow/Snakefile --cores "$JOBS" --keep-going \
  --config manifest="$MANIFEST" out="$OUT" build="$BUILD_DIR" || rc=$?
echo
if [[ -f "$OUT/results.md" ]]; then
  cat "$OUT/results.md"
  echo
fi
end=$(date +%s)
echo "Report: $OUT/index.html (table: $OUT/results.csv)"
echo "Main job in $(( end - job_start )) s wall: install and build $(( start - job_start )) s," \
  "comparison $(( end - start )) s ($(nproc) cores)"
exit $rc
