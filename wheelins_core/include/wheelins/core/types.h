// Core data types: IMU samples, navigation state, IMU errors, installation.
// Frames, signs and units: wheelins/core/conventions.h.
#pragma once

#include <vector>

#include "wheelins/core/rotation.h"

namespace wheelins {

// One IMU sample: rates averaged over (t - dt, t] (conventions.h, "IMU
// samples"). dt is the interval to the previous sample; the readers fill it
// from the timestamps (0 for the first sample of a file).
struct ImuSample {
  double t = 0.0;                    // [s]
  double dt = 0.0;                   // [s]
  Vec3 gyro = Vec3::Zero();          // omega_ib^b [rad/s]
  Vec3 accel = Vec3::Zero();         // f^b [m/s^2]
};
using ImuSeries = std::vector<ImuSample>;

// Odometer record: forward speed of the vehicle reference point.
struct OdoSample {
  double t = 0.0;      // [s]
  double speed = 0.0;  // [m/s]
};
using OdoSeries = std::vector<OdoSample>;

// Navigation state of the IMU in the n frame.
struct NavState {
  double t = 0.0;                     // [s]
  Vec3 p_n = Vec3::Zero();            // IMU position in n [m]
  Vec3 v_n = Vec3::Zero();            // IMU velocity in n [m/s]
  Quat q_n_b = Quat::Identity();      // attitude, rotates b to n (C_n_b)
  Mat3 C_n_b() const { return q_n_b.toRotationMatrix(); }
};

// IMU error terms (conventions.h, "IMU errors"):
//   gyro  measured = (I + diag(sg) + ng) true + bg,
//   accel measured = (1 + sa) * true + ba   (per axis).
struct ImuErrors {
  Vec3 bg = Vec3::Zero();  // gyro bias [rad/s]
  Vec3 ba = Vec3::Zero();  // accel bias [m/s^2]
  Vec3 sg = Vec3::Zero();  // gyro scale factor [-]
  Vec3 sa = Vec3::Zero();  // accel scale factor [-]
  // Gyro axis non-orthogonality N [rad] (zero diagonal by convention; zero
  // unless the EKF estimates its spin-axis column, factors/error_state.h).
  Mat3 ng = Mat3::Zero();

  // true gyro rate = (I + diag(sg) + ng)^-1 (measured - bg); with ng = 0
  // exactly (measured - bg) / (1 + sg), per axis.
  Vec3 CorrectGyro(const Vec3& measured) const {
    const Vec3 d = measured - bg;
    if (ng.isZero(0.0)) return d.cwiseQuotient(Vec3::Ones() + sg);
    Mat3 M = ng;
    M.diagonal() += Vec3::Ones() + sg;
    return M.inverse() * d;
  }

  // Remove the errors from a raw sample (gyro: CorrectGyro; accel:
  // (measured - ba) / (1 + sa)).
  ImuSample Correct(const ImuSample& raw) const {
    ImuSample s = raw;
    s.gyro = CorrectGyro(raw.gyro);
    s.accel = (raw.accel - ba).cwiseQuotient(Vec3::Ones() + sa);
    return s;
  }
};

// How the IMU sits on the wheel (conventions.h, "Installation parameters"
// and "General mounting").
struct WheelInstallation {
  // Nominal rotation from the IMU axes to the wheel-aligned frame (x along
  // the axle). Identity for the original Wheel-INS layout.
  Mat3 C_w0_b = Mat3::Identity();
  double mount_pitch = 0.0;    // d_theta [rad]
  double mount_heading = 0.0;  // d_psi [rad]
  Vec3 lever_arm_b = Vec3::Zero();  // IMU centre -> wheel centre, in b [m]
  double wheel_radius = 0.0;        // [m]
  AxleDirection axle = AxleDirection::kRight;

  // C_b^w = Rz(d_psi) Ry(d_theta) C_b^w0 (code name C_w_b).
  Mat3 C_w_b() const { return Rz(mount_heading) * Ry(mount_pitch) * C_w0_b; }
  // The axle direction (w-frame x axis) in b.
  Vec3 axle_b() const { return C_w_b().transpose() * Vec3::UnitX(); }
  // Forward wheel speed from a bias-corrected gyro sample [m/s].
  double WheelSpeed(const Vec3& gyro_b) const {
    return AxleSign(axle) * wheel_radius * axle_b().dot(gyro_b);
  }
};

// How a body (chassis) IMU sits in the vehicle, for the ODO/INS baseline
// with an external odometer (conventions.h, frame v).
struct BodyInstallation {
  Mat3 C_v_b = Mat3::Identity();    // rotates b to v
  Vec3 lever_arm_b = Vec3::Zero();  // IMU centre -> odometer point, in b [m]
};

// One epoch of a trajectory: an estimator's output or a reference. The point
// and the frame x it describes are stated by whoever fills it (IMU, wheel
// centre or vehicle); attitude is C_n_x.
struct TrajectoryPoint {
  double t = 0.0;                 // [s]
  Vec3 p_n = Vec3::Zero();        // [m]
  Vec3 v_n = Vec3::Zero();        // [m/s]
  Quat q_n_x = Quat::Identity();  // attitude of the described frame
};
using Trajectory = std::vector<TrajectoryPoint>;

// One epoch of simulated or reference truth (the project's truth file).
struct TruthRecord {
  double t = 0.0;                     // [s]
  Vec3 p_wheel_n = Vec3::Zero();      // wheel centre (v-frame origin) in n [m]
  Vec3 v_wheel_n = Vec3::Zero();      // its velocity in n [m/s]
  Vec3 rpy_vehicle = Vec3::Zero();    // C_n_v as Euler ZYX [rad]
  Vec3 rpy_imu = Vec3::Zero();        // C_n_b as Euler ZYX [rad]
  Vec3 p_imu_n = Vec3::Zero();        // IMU position in n [m]
  double distance = 0.0;              // travelled distance of the wheel centre [m]
};
using TruthSeries = std::vector<TruthRecord>;

}  // namespace wheelins
