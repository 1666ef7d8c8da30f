// Initial state of the EKF: static alignment or a configured attitude.
//
// Static alignment over the static period [t0, t0 + static_duration] at the
// start of the data (the vehicle at rest, conventions.h frames):
//   mean specific force f = mean(f^b) = C_b^n [0, 0, -g]
//     pitch theta = atan2(f_x, sqrt(f_y^2 + f_z^2))
//     roll  phi   = atan2(-f_y, -f_z)
//   gyro bias b_g = mean(omega^b) - C_b^n omega_ie^n   (omega_ie^n = 0
//     unless the mechanization includes Earth rotation)
// Heading: the configured vehicle heading psi_v (initial.vehicle_heading).
// The vehicle heading of a Wheel-IMU is the one of the measurement models
// (factors/model_util.h, LevelVehicleFromAxle): psi_v = heading(a^n) -
// AxleYaw(axle), a^b = C_w_b^T e_x the axle in b. With C_tilt = Ry(theta)
// Rx(phi), the IMU yaw that puts the vehicle heading at psi_v is
//     yaw = psi_v + AxleYaw(axle) - heading(C_tilt a^b)
// (the paper's eq. 1, psi_b = psi_v + 90 deg, when the IMU x axis is a
// right-pointing axle and there is no mounting angle). A vertical axle has
// no heading: an InputError.
// Configured attitude (initial.attitude_rpy, C_n_b as roll, pitch, yaw) takes
// precedence over the alignment of roll and pitch; a static period then
// still gives the gyro bias.
// ODO/INS mode: the vehicle heading of a body IMU is the heading of
// C_n_b C_v_b^T e_x; the same formula with the vehicle's x axis:
//     yaw = psi_v - heading(C_tilt x_v^b),  x_v^b = C_v_b^T e_x.
// The original Wheel-INS layout gives neither an attitude nor a heading:
// the original starts with Euler angles 0, so the IMU yaw is 0 there
// (trajectory in the original's frame) and roll/pitch come from the data.
// The static period is checked with the stationary detector
// (stationary_detector.h), its rates taken about the mean gyro of the first
// detector window and its thresholds at least kRestFactor times that
// window's statistics (FirstWindowRest; the wheel speed from the gyro minus
// that mean in Wheel-IMU mode), so that a MEMS gyro bias of a few deg/s or
// an idling engine's vibration is not taken for motion; a first window that
// does not look like rest (FirstWindowRest.at_rest false) is checked with
// the raw rates. If motion is detected before its configured end, the
// period is cut at the start of the first non-stationary window (logged as a
// warning), so that a configured period that overlaps the start of motion
// does not corrupt the gyro bias and the tilt.
// When no attitude can be found (no configured attitude and no static
// period, or no heading) InitialAlignment throws InputError naming the key.
#pragma once

#include <string>

#include "wheelins/core/config.h"
#include "wheelins/core/types.h"
#include "wheelins/estimation/stationary_detector.h"

namespace wheelins {
namespace estimation {

enum class Mode { kWheelImu, kOdoIns };
// "wheel_imu" / "odo_ins" (the config words, ekf.mode).
std::string ModeName(Mode mode);

struct AlignmentResult {
  NavState nav;           // t, p_n, v_n = 0, q_n_b
  ImuErrors errors;       // gyro bias from the static period, rest 0
  bool from_static = false;
  bool attitude_from_config = false;
  std::size_t static_samples = 0;
  double static_used = 0.0;  // [s] length of the static period actually used
  Vec3 mean_accel = Vec3::Zero();
  Vec3 mean_gyro = Vec3::Zero();
  // Over the static period used: rms |omega - mean_gyro| [rad/s] and the
  // largest per-axis std of f [m/s^2] (StationaryDetector::SetRestStatistics).
  double rest_gyro_rms = 0.0;
  double rest_accel_std = 0.0;
};

// The first `window` seconds from t0 (not past t_end): mean gyro, rms
// |omega - mean|, largest per-axis std of f, and whether it looks like rest
// (std of f below 5 m/s^2 and |mean gyro| below 0.2 rad/s).
struct RestPattern {
  bool at_rest = false;
  Vec3 gyro_mean = Vec3::Zero();
  double gyro_rms = 0.0;
  double accel_std = 0.0;
};
RestPattern FirstWindowRest(const ImuSeries& samples, double t0, double t_end, double window);

// Roll and pitch [rad] of C_n_b from a mean specific force at rest.
Vec3 TiltFromSpecificForce(const Vec3& f_b);

// IMU yaw such that the vehicle heading (see the header) is psi_v, for an
// IMU with the given roll and pitch. `axis_b` is the vehicle-fixed axis used
// (the axle for a Wheel-IMU, the vehicle's forward axis for a body IMU),
// `axis_heading_offset` its heading minus the vehicle heading (AxleYaw(axle)
// for the axle, 0 for forward). Throws std::domain_error for a vertical axis.
double YawForVehicleHeading(double roll, double pitch, double psi_v, const Vec3& axis_b,
                            double axis_heading_offset);

// Vehicle heading of an IMU attitude, the inverse of YawForVehicleHeading.
double VehicleHeadingOf(const Mat3& C_n_b, const Vec3& axis_b, double axis_heading_offset);

// The vehicle axis used for the heading and its offset, by mode (see above).
void HeadingAxis(const RunConfig& config, Mode mode, Vec3* axis_b, double* offset);

// Aligns from `samples` (the data from the start; only the static period is
// read). Throws InputError (config file, key) when impossible.
// `detector` options check the static period (enabled = false: no check).
AlignmentResult InitialAlignment(const RunConfig& config, Mode mode, const ImuSeries& samples,
                                 const StationaryOptions& detector = {});

}  // namespace estimation
}  // namespace wheelins
