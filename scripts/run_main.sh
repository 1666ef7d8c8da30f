#!/usr/bin/env bash
# The main job, one command from a fresh Debian 12 machine: install the
# dependencies, build, generate the bundled smoke dataset (simulated, with
# exact truth), run the estimators on it and print their summaries and
# scores against truth. Outputs go to out/smoke/<estimator>/.
#
# Estimators compared: the Wheel-INS EKF on the wheel-mounted IMU, and the
# ODO/INS baseline EKF on a body IMU with an external odometer.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build/release}
DATASET=${WHEELINS_DATASET:-smoke}
BUILD_DIR="$BUILD_DIR" scripts/generate_datasets.sh "$DATASET"
DATA=data/generated/$DATASET
OUT=out/$DATASET
RUN="$BUILD_DIR/apps/wheelins_run"

echo
echo "=== Wheel-INS EKF (wheel-mounted IMU) on $DATASET ==="
"$RUN" --config "$DATA/wheel_imu.yaml" --estimator ekf --output "$OUT/wheel_ekf" --minloglevel=1
echo
echo "=== ODO/INS EKF (body IMU + odometer) on $DATASET ==="
"$RUN" --config "$DATA/body_imu.yaml" --estimator ekf --output "$OUT/odo_ins_ekf" --minloglevel=1
echo
echo "Outputs (trajectories, IMU errors, std, summaries, scores): $OUT/"
