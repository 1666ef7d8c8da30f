// Writes an imported WID IMU (wid_trial.h) as a toolkit dataset folder:
//   imu.bin       Wheel-INS binary IMU file (io.h), the SENSOR clock (the
//                 DOT file's first row at t = 0), rad/s and m/s^2;
//   truth.txt     the project truth file (io.h): the reference update epochs
//                 only, local NED about the first epoch, REFERENCE clock. The
//                 point is the GNSS antenna; attitudes and p_imu_n are NaN;
//   odometer.txt  (body IMU only) forward wheel speed of another hub IMU in
//                 the reference clock (wid_trial.h WheelOdometer);
//   config.yaml   native run configuration (docs/config.md): imu.time_offset
//                 = -L puts the IMU in the reference clock; start/end times
//                 bound the run to the reference; installation (axle_axis,
//                 axle_direction, wheel_radius, lever_arm) or body (C_v_b);
//                 initial.vehicle_heading from the reference track;
//                 initial.static_duration the standstill at the start;
//                 imu_noise the starting values of kDot* below;
//                 updates.wheel_speed_std = kDotWheelSpeedStd;
//                 ekf.stationary thresholds scaled to the recording's own
//                 standstill (StandstillStatistics below);
//   import_summary.txt  the printed summary.
#pragma once

#include <optional>
#include <string>

#include "wheelins/importers/wid_trial.h"

namespace wheelins {
namespace importers {

// Starting noise values for an Xsens DOT, in configuration units
// (docs/config.md). Datasheet-order white noise; biases and scale factors
// loose (the README reports gyro biases of a few deg/s).
constexpr double kDotArwDegPerSqrtHour = 0.5;
constexpr double kDotVrwMPerSecPerSqrtHour = 0.1;
constexpr double kDotGyroBiasStdDegPerHour = 3600.0;
constexpr double kDotAccelBiasStdMilliGal = 5000.0;
constexpr double kDotScaleStdPpm = 5000.0;
constexpr double kDotCorrTimeHours = 1.0;
// Std of the wheel-speed / NHC (and ODO/NHC) update rows [m/s], written as
// updates.wheel_speed_std for all three rows. The EKF's default ([0.035,
// 0.02, 0.02], a small robot's wheel) makes the chi-square gate reject up to
// a quarter of the updates of a DOT on a car wheel (tyre deformation, road
// roughness, the steered wheels' turns): the innovations are larger than
// modelled. docs/wid.md "Results" gives the sweep (0.05 / 0.1 / 0.2 m/s).
constexpr double kDotWheelSpeedStd = 0.1;
// In-plane lever arms shorter than this are written as zero (a hub IMU: the
// fit only measures mounting noise there).
constexpr double kMinWrittenLeverArm = 0.03;  // [m]

// Stationary-detector thresholds for the EKF (docs/config.md "ekf"). The
// detector compares the RAW rms(|omega^b|) and the largest per-axis std(f^b)
// over a window with fixed thresholds; a DOT's raw gyro carries biases of a
// few deg/s and the car's idling engine shakes the wheel by ~0.1-0.3 m/s^2,
// both far above the EKF's defaults (0.573 deg/s, 3 vrw/sqrt(dt) + 0.05 m/s^2),
// so no stop would ever be detected. The importer measures, over the initial
// standstill, the largest windowed value of both statistics and writes
//   threshold = kStationaryThresholdFactor * measured, at least the floor.
// A wheel rolling at 0.1 m/s with r = 0.29 m spins at 20 deg/s, well above
// any threshold written for these recordings (largest a few deg/s).
constexpr double kStationaryWindow = 0.5;             // [s] = ekf.stationary.window default
constexpr double kStationaryThresholdFactor = 2.0;
constexpr double kStationaryGyroFloorDegPerSec = 0.573;  // the EKF default (0.01 rad/s)
constexpr double kStationaryAccelFloor = 0.1;            // [m/s^2]

struct StandstillStatistics {
  bool valid = false;           // at least one full window in the standstill
  double gyro_rms_max = 0.0;    // [rad/s] largest windowed rms(|omega^b|)
  double accel_std_max = 0.0;   // [m/s^2] largest windowed per-axis std(f^b)
};

// The statistics of the stationary detector (ekf/stationary_detector.h:
// dt-weighted, per window of `window` s, windows stepped by half a window)
// over the samples with t0 <= t <= t1 (sensor clock).
StandstillStatistics MeasureStandstill(const ImuSeries& samples, double t0, double t1,
                                       double window = kStationaryWindow);

struct WidDatasetOptions {
  double radius = 0.29;                 // [m] written to the config
  std::optional<Vec3> lever_arm_b;      // override the estimate [m]
  const WidImuImport* odometer = nullptr;  // body IMU: the wheel IMU for odometer.txt
  std::string trial_label;              // written in the config's comments
};

struct WidDatasetFiles {
  std::string imu, truth, odometer, config, summary;
};

// Creates `output_dir` if needed and writes the files above. Throws
// InputError if a file cannot be written.
WidDatasetFiles WriteWidDataset(const WidImuImport& imp, const WidDatasetOptions& options,
                                const std::string& output_dir);

}  // namespace importers
}  // namespace wheelins
