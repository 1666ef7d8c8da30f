// Writes an imported WID IMU (wid_trial.h) as a toolkit dataset folder:
//   imu.bin       Wheel-INS binary IMU file (io.h), the SENSOR clock (the
//                 DOT file's first row at t = 0), rad/s and m/s^2;
//   truth.txt     the project truth file (io.h): the reference update epochs
//                 only, local NED about the first epoch, REFERENCE clock. The
//                 point is the GNSS antenna; attitudes and p_imu_n are NaN;
//   odometer.txt  (body IMU only) forward wheel speed of another hub IMU in
//                 the reference clock (wid_trial.h WheelOdometer);
//   gnss.txt      GNSS.csv's 5 Hz RTK update epochs (held rows dropped,
//                 wid_gnss.h ToGnssFixes) as a KF-GINS GNSS file
//                 (wheelins/core/gnss_io.h), REFERENCE clock, the antenna's
//                 geodetic position with the std WidDatasetOptions::gnss_std
//                 (GNSS.csv has no accuracy columns);
//   config.yaml   native run configuration (docs/config.md): imu.time_offset
//                 = -L puts the IMU in the reference clock; start/end times
//                 bound the run to the reference; installation (axle_axis,
//                 axle_direction, wheel_radius, lever_arm) or body (C_v_b);
//                 initial.vehicle_heading from the reference track;
//                 gnss: {path: gnss.txt, lever_arm, origin} when
//                 WidDatasetOptions::gnss_section: lever_arm [m] the antenna
//                 from the wheel centre in the vehicle frame v, written as
//                 zero (WID does not document the antenna's position; its
//                 README: roughly 1 to 1.5 m from any wheel), origin [deg,
//                 deg, m] the n origin (the reference's first epoch, the
//                 origin of truth.txt);
//                 initial.static_duration the standstill at the start;
//                 imu_noise the starting values of kDot* below;
//                 updates.wheel_speed_std = kDotWheelSpeedStd (no
//                 stationary thresholds: the EKF's detector compares
//                 bias-corrected rates and learns the vibration at rest
//                 from the static alignment, stationary_detector.h);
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
// Std of the GNSS positions written to gnss.txt [m] north, east, down: RTK
// fixed (the WID README: "RTK-grade, about 1 cm"; issue 19 models RTK fixed
// at about 2 cm), the vertical twice the horizontal as is usual for RTK.
// Overridden by wheelins_import_wid --gnss_std.
constexpr double kWidRtkStdHorizontal = 0.02;
constexpr double kWidRtkStdVertical = 0.04;

// gnss.txt: the name the config's gnss: section (WidGnssSection) gives.
constexpr const char* kWidGnssFileName = "gnss.txt";

struct WidDatasetOptions {
  double radius = 0.29;                 // [m] written to the config
  std::optional<Vec3> lever_arm_b;      // override the estimate [m]
  const WidImuImport* odometer = nullptr;  // body IMU: the wheel IMU for odometer.txt
  std::string trial_label;              // written in the config's comments
  // gnss.txt's std [m] north, east, down.
  Vec3 gnss_std = Vec3(kWidRtkStdHorizontal, kWidRtkStdHorizontal, kWidRtkStdVertical);
  bool gnss_section = true;             // write the config's gnss: section
};

struct WidDatasetFiles {
  std::string imu, truth, odometer, gnss, config, summary;
};

// The config's gnss: section as config.yaml writes it (path gnss.txt, the
// lever arm written as zero "from <lever_arm_from>", the n origin); `fixes`
// is the number of epochs of gnss.txt. Also written into vehicle.yaml
// (wid_vehicle.h).
std::string WidGnssSection(const WidImuImport& imp, const Vec3& gnss_std, std::size_t fixes,
                           const std::string& lever_arm_from);
// The config's updates: and mechanization: sections (the sections a
// vehicle.yaml shares, wheelins/core/vehicle_config.h).
std::string WidSharedSections(const WidImuImport& imp);

// Creates `output_dir` if needed and writes the files above. Throws
// InputError if a file cannot be written.
WidDatasetFiles WriteWidDataset(const WidImuImport& imp, const WidDatasetOptions& options,
                                const std::string& output_dir);

}  // namespace importers
}  // namespace wheelins
