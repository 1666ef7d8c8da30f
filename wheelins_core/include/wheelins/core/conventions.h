// wheelins conventions: the one place where frames, signs and units are stated.
//
// Every module of the toolkit cites this header; nothing else may introduce a
// frame, a sign or a unit of its own. The project-wide reference is
// ../shared/docs/conventions.md (frames and symbols agreed with the simulator
// and the scoring), and the Wheel-INS paper (Niu et al., IEEE Sensors J.).
//
// ---------------------------------------------------------------------------
// Frames
// ---------------------------------------------------------------------------
//  n  local level, north-east-down (NED), origin at the start point.
//     Gravity g^n = [0, 0, +g], g = kDefaultGravity unless configured.
//     Earth rotation and transport rate are ignored by default (as in
//     Wheel-INS); the mechanization can include Earth rotation
//     (omega_ie^n = Omega [cos(lat), 0, -sin(lat)]).
//  v  vehicle, forward-right-down (FRD). For a Wheel-IMU its origin is the
//     centre of the wheel that carries the IMU; for a body IMU, the point
//     where the odometer speed is measured (usually the rear axle centre).
//  w  wheel, origin at the wheel centre, x along the axle. It spins about x
//     with the wheel. At wheel angle 0:
//        axle direction to the vehicle's right: C_w^v = Rz(+90 deg)
//        axle direction to the vehicle's left:  C_w^v = Rz(-90 deg)
//     The direction is a configuration value (AxleDirection), never a hidden
//     sign.
//  b  IMU body axes: the gyro and accelerometer outputs are in b.
//
// Chain:  C_b^n = C_v^n * C_w^v * Rx(alpha) * C_b^w
//     alpha is the wheel angle; C_b^w the mounting of the IMU in the wheel.
//
// General mounting: the IMU axes need not have x along the axle (the WID hub
// IMUs spin about their z axis). The installation gives a nominal rotation
// C_b^w0 (any axis, any sign: a signed permutation or any rotation) from the
// IMU axes to a nominal wheel-aligned frame w0, and the small mounting angles
// act on top of it in the wheel frame:
//        C_b^w = Rz(d_psi) * Ry(d_theta) * C_b^w0
// The original Wheel-INS layout (IMU x along the axle) is C_b^w0 = I.
// A roll about the axle only shifts the wheel angle and is not modelled.
//
// ---------------------------------------------------------------------------
// Rotations
// ---------------------------------------------------------------------------
//  C_a^b (code: C_b_a) maps coordinates in a to coordinates in b:
//     x^b = C_a^b x^a.  Code names read "C_<to>_<from>": C_n_b = C_b^n.
//  Quaternions: Eigen::Quaternion (storage x, y, z, w); q_n_b rotates b to n,
//     q_n_b.toRotationMatrix() == C_n_b. Hamilton product.
//  Euler angles: ZYX, yaw psi, pitch theta, roll phi,
//     C_n_b = Rz(psi) * Ry(theta) * Rx(phi); vectors stored [roll, pitch, yaw].
//  Rotation vector: Exp(phi) = exp(skew(phi)); skew(a) b = a x b.
//  Attitude error (EKF, phi-angle model, paper eq. 6-7): phi is resolved in
//     n and C_n_b_est = (I - [phi x]) C_n_b_true; feedback applies
//     C_n_b <- Exp(phi) C_n_b_est.
//
// ---------------------------------------------------------------------------
// Installation parameters
// ---------------------------------------------------------------------------
//  Lever arm l^b (original key WheelLA): from the IMU centre to the wheel
//     centre, in b.  p_wheel^n = p_imu^n + C_n_b l^b,
//                    v_wheel^n = v_imu^n + C_n_b (omega_nb^b x l^b).
//  Wheel speed from the gyro: omega_spin = (C_w^b e_x) . omega^b
//     = e_x^T C_b^w omega^b, the rate about the axle (code:
//     (C_w_b * omega_b).x()). Rolling forward at speed v spins a wheel at -v/r about an
//     axle pointing right, so
//        v = -r * omega_spin  (axle direction right)
//        v = +r * omega_spin  (axle direction left)
//     see AxleSign().
//  Wheel-speed/NHC measurement: the v-frame velocity of the wheel centre is
//     [v, 0, 0] up to noise, with
//        v_wheel^v = C_v_n (v_imu^n + C_n_b (omega_nb^b x l^b)).
//
// ---------------------------------------------------------------------------
// IMU errors
// ---------------------------------------------------------------------------
//  measured = (1 + s) * true + b + noise, per axis (paper eq. 8); each
//  sensor error is a first-order Gauss-Markov process.
//  EKF error state (paper eq. 6): [dr^n, dv^n, phi, b_g, b_a, s_g, s_a].
//  The gyro's axis non-orthogonality N (off-diagonal) makes it
//  measured = (I + diag(s) + N) true + b + noise; its column along the
//  axle puts N e_a omega_spin on the other two axes (conventions.md). The
//  EKF can estimate those two elements (optional states after s_a,
//  factors/error_state.h: kNg); otherwise N = 0 in the model.
//
// ---------------------------------------------------------------------------
// IMU samples
// ---------------------------------------------------------------------------
//  A sample at time t_k holds the angular rate and specific force AVERAGED
//  over (t_{k-1}, t_k], as a real IMU delivers them (rad/s, m/s^2). Increments
//  are accepted by readers and converted (increment / dt) on load.
//  Specific force f = a - g: a level IMU at rest reads f^b = [0, 0, -g].
//
// ---------------------------------------------------------------------------
// Units
// ---------------------------------------------------------------------------
//  SI inside the code (m, s, rad, m/s, m/s^2, rad/s). Configuration files use
//  the units people write (deg, deg/h, deg/sqrt(h), m/s/sqrt(h), mGal, ppm,
//  hours); they are converted in one place, wheelins/core/config.h, with the
//  constants below.
#pragma once

#include <cmath>

namespace wheelins {

// Gravity magnitude used when none is configured [m/s^2].
constexpr double kDefaultGravity = 9.782940329221166;
// Earth rotation rate [rad/s] (WGS-84).
constexpr double kEarthRate = 7.2921151467e-5;
// WGS-84 ellipsoid: semi-major axis and flattening (the defining constants,
// as GeographicLib::Constants::WGS84_a/WGS84_f), first eccentricity squared.
constexpr double kWgs84A = 6378137.0;
constexpr double kWgs84F = 1.0 / 298.257223563;
constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;
constexpr double kSecondsPerHour = 3600.0;
// Unit conversions for configuration values (applied only in wheelins_core/src/run_config.cc).
constexpr double kDegPerHourToRadPerSec = kDegToRad / kSecondsPerHour;
constexpr double kDegPerSqrtHourToRadPerSqrtSec = kDegToRad / 60.0;  // ARW
constexpr double kMPerSecPerSqrtHourToMPerSecPerSqrtSec = 1.0 / 60.0;  // VRW
constexpr double kMilliGalToMPerSec2 = 1e-5;
constexpr double kPpm = 1e-6;

// Which way the wheel frame's x axis (the axle) points in the vehicle frame.
enum class AxleDirection { kRight, kLeft };

// Sign s such that the forward wheel speed is v = s * r * omega_spin, with
// omega_spin the rate about the w-frame x axis (see the header comment).
constexpr double AxleSign(AxleDirection d) {
  return d == AxleDirection::kRight ? -1.0 : +1.0;
}

// Yaw of C_w^v at wheel angle 0: +90 deg for a right axle, -90 deg for a left
// one (C_w^v = Rz(AxleYaw)).
constexpr double AxleYaw(AxleDirection d) {
  return d == AxleDirection::kRight ? +kPi / 2.0 : -kPi / 2.0;
}

}  // namespace wheelins
