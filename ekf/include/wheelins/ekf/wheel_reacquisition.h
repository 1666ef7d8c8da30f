// Re-acquisition of a Wheel-IMU's attitude and speed from a short window of
// data, after a gap in the data or a detected divergence (wheel_ins_filter.h).
//
// Frames, signs, units: wheelins/core/conventions.h (n = NED, b = IMU,
// C_n_b rotates b to n; the specific force f = a - g, g^n = [0, 0, g]).
//
// What is observable. Across a gap the wheel's rotation angle about the axle
// is lost (at 14 rad/s a 1.6 s gap is 22 rad), while the axle's heading and
// tilt change only as slowly as the vehicle turns. Over a short window after
// the gap (samples k = 0..K, error-corrected, the fix is for the epoch t_0
// of sample 0):
//   - the gyro gives the relative attitude R_k = C_b0_bk exactly enough
//     (products of Exp(omega_k dt_k), k >= 1, R_0 = I);
//   - the specific force of the wheel CENTRE in b_k is
//       f_c,k = f_k + omega_k x (omega_k x l^b)
//     (l^b IMU -> wheel centre; the IMU's centripetal term removed; the
//     tangential term alpha x l^b, below 0.03 m/s^2 for a car's hub, is left
//     out), and f_c^n = a_c^n - g^n is constant over a short window up to the
//     vehicle's acceleration change, so
//       f_c,k = R_k^T u + c + noise,   u = C_b0_n (a_c^n - g^n),
//     with c a constant residual in b (the centripetal term of an error in
//     the configured lever arm). u and c are solved by linear least squares
//     with the prior c ~ N(0, offset_prior_std^2) (which decides c when the
//     wheel turns too little to separate it from u); gravity's phase in the
//     wheel plane, i.e. the rotation angle about the axle, is the direction
//     of u there. The axle's tilt (the vehicle's roll) is in u as well.
//   - a_c^n is the vehicle's acceleration: forward from the slope of a
//     straight-line fit of the wheel speed (gyro, WheelSpeed) over the window,
//     lateral V r (r the yaw rate of the fix); the road pitch is not
//     observable from one wheel (it is confounded with the wheel angle) and is
//     taken as zero: a slope s leaves an attitude error of a_fwd (1 - cos s) /
//     g, negligible.
// The fix: the attitude C_n_b0 that maps u onto a_c^n - g^n (the minimal
// rotation of the predicted attitude, then a rotation about the gravity
// vector that restores the predicted heading of the axle; three fixed-point
// iterations, as a_c^n depends on the heading and the yaw rate), and the
// forward wheel speed V_0 at t_0 from the fit. The heading is NOT observable
// from gravity: it is the caller's prediction (the heading before the gap
// advanced by the yaw rate).
#pragma once

#include "wheelins/core/types.h"

namespace wheelins {
namespace ekf {

struct ReacquisitionOptions {
  double window = 0.5;              // [s] of data after the gap or the divergence
  double specific_force_std = 1.0;  // [m/s^2] per sample (noise, vibration)
  double offset_prior_std = 0.2;    // [m/s^2] prior std of the constant residual c
};

struct WheelAttitudeFix {
  bool ok = false;          // false: fewer than two samples, or a vertical axle
  Mat3 C_n_b = Mat3::Identity();  // at the first sample's time
  double speed = 0.0;       // [m/s] forward wheel speed at the first sample (fit)
  double accel = 0.0;       // [m/s^2] forward acceleration over the window (fit slope)
  double yaw_rate = 0.0;    // [rad/s] mean yaw rate over the window (with C_n_b)
  Vec3 u_b0 = Vec3::Zero(); // [m/s^2] the wheel centre's specific force in b_0
  Vec3 offset_b = Vec3::Zero();  // [m/s^2] the constant residual c
  double residual_rms = 0.0;     // [m/s^2] of the least-squares fit
  double wheel_angle = 0.0;      // [rad] turned about the axle over the window
};

// `corrected`: error-corrected samples (ImuErrors::Correct), the first one is
// the epoch of the fix (its interval is not used). `C_n_b_predicted`: the
// attitude whose axle heading the fix keeps. `gravity` [m/s^2].
WheelAttitudeFix ReacquireWheelAttitude(const ImuSeries& corrected, const WheelInstallation& inst,
                                        const Mat3& C_n_b_predicted, const Vec3& omega_ie_n,
                                        double gravity, const ReacquisitionOptions& options);

}  // namespace ekf
}  // namespace wheelins
