// What a wheel IMU recording and its reference say about the installation:
// the axle axis and direction, the rolling radius implied by the reference
// distance, the initial heading from the reference track, the lever arm from
// the centripetal acceleration, and the standstill at the start. Frames and
// signs: wheelins/core/conventions.h.
#pragma once

#include <string>

#include "wheelins/core/conventions.h"
#include "wheelins/core/types.h"

namespace wheelins {
namespace estimation {

// ---------------------------------------------------------------------------
// Axle axis
// ---------------------------------------------------------------------------
// The axle is the IMU axis carrying most of the gyro energy (sum of omega^2
// over the recording): a rolling wheel spins about its axle at v/r, far more
// than it turns about any other axis. axle_b = +e_axis, the w-frame x axis.
// The direction (where +e_axis points) follows from the sign of the net
// wheel angle theta = integral of omega_axis dt: rolling forward spins at
// -v/r about an axle pointing right (conventions.h), so a negative net angle
// means +e_axis points to the vehicle's right, a positive one to the left.
// This assumes the recording travels forward on the whole (true of any
// drive); the caller can override it.
// C_w0_b is the cyclic permutation taking e_axis to w x, e_{axis+1} to w y,
// e_{axis+2} to w z (a proper rotation, det +1).
struct AxleEstimate {
  int axis = 0;                    // 0, 1, 2 = IMU x, y, z
  double energy_fraction = 0.0;    // share of sum omega^2 on that axis
  double net_angle = 0.0;          // integral of omega_axis dt [rad]
  AxleDirection direction = AxleDirection::kRight;
  Vec3 axle_b = Vec3::UnitX();
  Mat3 C_w0_b = Mat3::Identity();
};
AxleEstimate DetectAxle(const ImuSeries& imu);

// The cyclic permutation for an axle along IMU axis `axis` (see above).
Mat3 AxleAxisRotation(int axis);

// ---------------------------------------------------------------------------
// Mounting angles: the spin axis measured in b
// ---------------------------------------------------------------------------
// The nominal axle (a signed IMU axis, AxleEstimate) is only as good as the
// holder: the true axle a^b is the principal axis of the bias-free gyro,
// the unit eigenvector of the largest eigenvalue of
//   S = sum_k (omega_k - b)(omega_k - b)^T   over |omega_k - b| > min_rate,
// with b the mean rate over the standstill before static_end (sensor clock;
// zero if there is none), its sign chosen along the nominal axle. With the
// mounting of conventions.h, C_b^w = Rz(d_psi) Ry(d_theta) C_b^w0, the axle
// x_w expressed in w0 is (Rz Ry)^T e_x = [cos(d_psi) cos(d_theta),
// -sin(d_psi), cos(d_psi) sin(d_theta)], so with a0 = C_w0_b a^b:
//   d_psi = -asin(a0_y),   d_theta = atan2(a0_z, a0_x)
// and then C_w_b a^b = e_x exactly. A roll about the axle is not observable
// and not modelled. Zero angles (valid = false) when fewer than
// kMinMountSamples samples spin fast enough.
constexpr int kMinMountSamples = 100;
struct MountEstimate {
  double mount_pitch = 0.0;    // d_theta [rad]
  double mount_heading = 0.0;  // d_psi [rad]
  Vec3 spin_axis_b = Vec3::UnitX();  // a^b (unit)
  double tilt = 0.0;           // angle between a^b and the nominal axle [rad]
  int samples = 0;
  bool valid = false;
};
MountEstimate EstimateMountAngles(const ImuSeries& imu, const AxleEstimate& axle,
                                  double static_end, double min_rate = 5.0);

// ---------------------------------------------------------------------------
// Standstill at the start
// ---------------------------------------------------------------------------
// Time [s, reference clock] of the first reference epoch farther than
// `min_distance` (horizontal) from the first epoch: the vehicle stands still
// before it.
double FirstMotionTime(const TruthSeries& reference, double min_distance = 0.2);

// The standstill at the start read from the IMU itself (it does not depend
// on the reference, which may creep or start late). Windows of
// kStandstillWindow seconds, stepped by half a window from the first sample:
// the first window is the rest pattern, b = its mean gyro, f0 its mean
// specific force, s0 = rms |omega - b| and sf = the largest per-axis std of
// f over it. The first window is at rest only if |b| < kStandstillMaxRate (a
// wheel rolling at 0.1 m/s on r = 0.3 m turns at 19 deg/s; a MEMS bias is a
// few deg/s), s0 < kStandstillMaxGyroStd and sf < kStandstillMaxAccelStd (a
// wheel that turns a revolution per window sees gravity turn, a std of ~7
// m/s^2; an idling car's front wheel DOT reads up to 3 m/s^2 at rest). A
// later window of N samples is still while
//   rms |omega - b| < max(kStandstillGyroFactor s0, kStandstillGyroFloor)
//   |mean f - f0|   < max(kStandstillAccelShift, kStandstillGyroFactor sf / sqrt(N))
// (a vehicle pulling away shifts the mean f by its acceleration; the second
// bound is the noise of a window mean). `end` is the start of the first
// window that is not still (sensor clock, from the first sample's time), or
// the end of the data.
constexpr double kStandstillWindow = 0.5;          // [s]
constexpr double kStandstillMaxRate = 0.2;         // [rad/s] (11.5 deg/s)
constexpr double kStandstillMaxAccelStd = 5.0;     // [m/s^2]
constexpr double kStandstillMaxGyroStd = 0.1;      // [rad/s] (5.7 deg/s)
constexpr double kStandstillGyroFactor = 4.0;
constexpr double kStandstillGyroFloor = 0.0175;    // [rad/s] (1 deg/s)
constexpr double kStandstillAccelShift = 0.3;      // [m/s^2]
struct ImuStandstill {
  bool found = false;         // the first window is at rest
  double end = 0.0;           // [s] sensor clock
  Vec3 gyro_bias = Vec3::Zero();  // b [rad/s]
  double gyro_rms = 0.0;      // s0 [rad/s]
  double gyro_threshold = 0.0;    // [rad/s]
};
ImuStandstill ImuStandstillAtStart(const ImuSeries& imu);

// ---------------------------------------------------------------------------
// Implied radius
// ---------------------------------------------------------------------------
// r = D / |theta|: D the reference horizontal path length between t_begin and
// t_end (reference clock), theta the wheel angle integrated from the gyro,
// sum over samples of (omega_spin - b_spin) dt, over the same span mapped to
// the sensor clock (t_sensor = t_ref + L). b_spin is the mean spin rate over
// the standstill before `static_end` (sensor clock; no correction if
// static_end <= the first sample). The reference's path length includes its
// noise at stops (~1 cm per epoch for RTK); reversing would shorten theta.
struct RadiusEstimate {
  double radius = 0.0;             // [m]
  double reference_distance = 0.0; // D [m]
  double wheel_angle = 0.0;        // |theta| [rad]
  double spin_bias = 0.0;          // b_spin [rad/s]
};
RadiusEstimate ImpliedRadius(const ImuSeries& imu, const Vec3& axle_b, double offset,
                             const TruthSeries& reference, double static_end);

// ---------------------------------------------------------------------------
// Initial heading
// ---------------------------------------------------------------------------
// Heading psi = atan2(dE, dN) of the displacement from the first reference
// epoch to the first epoch at least `distance` metres (horizontal) from it:
// the direction of the first metres of motion. The reference point is the
// GNSS antenna, not the wheel: a turn within those metres biases it.
struct HeadingEstimate {
  double heading = 0.0;  // [rad], in (-pi, pi]
  double t = 0.0;        // time of the epoch used [s]
  double distance = 0.0; // its distance from the start [m]
  bool found = false;
};
HeadingEstimate InitialHeading(const TruthSeries& reference, double distance = 5.0);

// ---------------------------------------------------------------------------
// Lever arm from the centripetal acceleration
// ---------------------------------------------------------------------------
// A rigid IMU at p^b from the wheel centre (l^b = -p^b, IMU centre -> wheel
// centre, conventions.h) reads
//   f^b = f_centre^b + omega_dot x p + omega x (omega x p)
//       = f_centre^b - M(omega, omega_dot) l^b,  M = [omega_dot x] + [omega x]^2.
// While the wheel rolls, gravity and the hub acceleration rotate in b at the
// spin rate and average out; they are modelled as a constant c plus noise.
// Least squares of f_k = c - M_k l over the samples whose spin rate exceeds
// min_rate (omega_dot by central differences). The component of l along the
// axle is not observable from a spin about the axle ([omega x]^2 and
// [omega_dot x] annihilate it), so l is solved in the wheel plane only
// (l = P l_2, P an orthonormal basis of the plane normal to axle_b) and its
// axle component is 0: 5 unknowns (c, l_2).
struct LeverArmEstimate {
  Vec3 lever_arm_b = Vec3::Zero();  // l^b [m], in the wheel plane
  Vec3 constant_b = Vec3::Zero();   // c [m/s^2]
  double rms_residual = 0.0;        // [m/s^2]
  int samples = 0;
  bool valid = false;
};
LeverArmEstimate EstimateLeverArm(const ImuSeries& imu, const Vec3& axle_b, double min_rate = 5.0);

// ---------------------------------------------------------------------------
// Body IMU (chassis): rotation to the vehicle frame
// ---------------------------------------------------------------------------
// Roll and pitch from the mean specific force over the standstill
// (f^v = [0, 0, -g] at rest, FRD); the yaw of the IMU in the vehicle from the
// longitudinal acceleration: the levelled horizontal specific force f_h is
// regressed on the reference's forward acceleration a = d|v|/dt (mapped to
// the sensor clock with L), both smoothed by a centred moving average of
// smoothing_window seconds: the forward axis x_v is the direction of
// sum a_k f_h,k; z_v = -mean(f) at rest, y_v = z_v x x_v; C_v_b has rows
// x_v, y_v, z_v. The vehicle's pitch at the standstill is absorbed into it.
struct BodyMountEstimate {
  Mat3 C_v_b = Mat3::Identity();
  Vec3 rpy_b_in_v = Vec3::Zero();  // Euler ZYX of C_v_b [rad]
  double fit_correlation = 0.0;    // corr of a_k with the forward component
  bool valid = false;
};
BodyMountEstimate EstimateBodyMount(const ImuSeries& imu, double offset,
                                    const TruthSeries& reference, double static_end,
                                    double smoothing_window = 1.0);

}  // namespace estimation
}  // namespace wheelins
