#!/usr/bin/env bash
# Generates the bundled simulated datasets (docs/datasets.md) into
# data/generated/<name>/ with wheelins_simulate. Deterministic: the same
# definition and seed give byte-identical files.
#
#   scripts/generate_datasets.sh                 # all: smoke robot-track1 car-track3
#   scripts/generate_datasets.sh robot-track1    # one
#   scripts/generate_datasets.sh car2w-track3 robot2w-track1   # the two-wheel
#                                     vehicles (issue 20), not part of "all"
# Environment: BUILD_DIR (default build/release), the folder where the
# wheelins_simulate program was built (apps/wheelins_simulate inside it);
# it is built there if missing.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build/release}"
SIM="$BUILD_DIR/apps/wheelins_simulate"
if [[ ! -x "$SIM" ]]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j2 --target wheelins_simulate
fi
NAMES=("$@")
if [[ ${#NAMES[@]} -eq 0 ]]; then NAMES=(smoke robot-track1 car-track3); fi
for name in "${NAMES[@]}"; do
  def="$ROOT/data/$name/simulation.yaml"
  if [[ ! -f "$def" ]]; then echo "no definition $def" >&2; exit 1; fi
  start_ns=$(date +%s%N)
  "$SIM" --config "$def" --output "$ROOT/data/generated/$name" --minloglevel=1
  end_ns=$(date +%s%N)
  ms=$(( (end_ns - start_ns) / 1000000 ))
  printf '%s: %d.%03d s wall, %s on disk\n' "$name" $((ms / 1000)) $((ms % 1000)) \
    "$(du -sh "$ROOT/data/generated/$name" | cut -f1)"
done
