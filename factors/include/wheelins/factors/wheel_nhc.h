// Wheel-IMU wheel speed + non-holonomic constraints (the Wheel-INS
// observation, paper Section III-B, eq. for delta z_v).
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// Measurement: the raw gyro averaged over the speed window, omega~^b, and
// the noise of the three rows. With the state's gyro errors (paper eq. 8)
//   omega_ib^b = (omega~^b - b_g) ./ (1 + s_g)
//   omega_nb^b = omega_ib^b - C_b_n omega_ie^n           (omega_ie^n: member, 0 default)
// the measured wheel-centre velocity in v is
//   z = [v, 0, 0]^T,  v = AxleSign(axle) * r * k_r * (C_w_b omega_nb^b)_x
// (the spin is taken from omega_nb^b, Earth rate removed when omega_ie^n is
// given: the wheel spins relative to the ground, and a real gyro also senses
// the Earth rate along the axle; with omega_ie^n = 0, omega_nb = omega_ib as
// in the paper and conventions.h)
// (r: nominal radius, k_r: radius_scale, C_w_b = Rz(d_psi) Ry(d_theta) C_w0_b),
// and the predicted one
//   h(x) = C_v_n ( v^n + C_n_b (omega_nb^b x l^b) ).
// Residual r = h(x) - z, rows [speed, lateral, vertical] (kRowSpeed, ...),
// not whitened.
//
// Gyro compensation of the speed (gyro_compensation; config key
// updates.wheel_speed_gyro_compensation, original ifCompVel, "use the gyro
// bias to compensate the wheel velocity"): true (default) takes the spin
// from the corrected omega_nb^b above; false from the raw gyro,
//   v = AxleSign * r * k_r * (C_w_b (omega~^b - C_b_n omega_ie^n))_x,
// so the speed row has no b_g, s_g columns (the lever-arm term of h(x)
// always uses the corrected rate).
//
// Noise and road slopes. The level vehicle frame cannot see the road pitch
// theta (a Wheel-IMU's pitch is its roll about the axle): on a slope the
// true wheel-centre velocity is V [cos theta, 0, -sin theta] in the level
// frame, so the vertical row carries V sin theta and the speed row
// -V (1 - cos theta), neither in the model. Treated as noise with a road
// slope std s (road_slope_std, rad; 0 = level roads) at the measured speed
// magnitude V (speed_for_noise, set by the user from the wheel speed):
//   sigma_v'^2 = sigma_vertical^2 + (V sin s)^2,
//   sigma_s'^2 = sigma_speed^2 + (V (1 - cos s))^2,
// SqrtInformation() = diag(1 / [sigma_s', sigma_lateral, sigma_v']). The
// slope is correlated over a hill, not white: this is an honest envelope of
// its size, not a model of its time structure (docs/models.md).
//
// Speed in the wheel plane (speed_in_wheel_plane; updates.
// wheel_speed_in_wheel_plane, default false = the paper's row above): the
// wheel rolls in its own plane, so r k_r omega is the wheel centre's speed in
// that plane, whatever the slope. With it the speed row is
//   sign(v_x) sqrt(v_x^2 + v_z^2) - v     (v_wheel_v = [v_x, v_y, v_z]),
// exact on a slope (the V (1 - cos theta) above is gone, and with it the
// speed row's slope noise), v_x below kMinPlaneSpeed falling back to v_x
// (the square root has no derivative at rest). The lateral and vertical
// rows are unchanged.
//
// The vehicle frame C_v_n. The paper sets psi_v = psi_b - 90 deg with
// roll = pitch = 0; that is exact only when the IMU x axis is a right-pointing
// axle (C_w_b = I). The general choice used here: the axle is the one
// direction the Wheel-IMU knows in the vehicle, so the vehicle y axis is the
// horizontal projection of the axle direction in n,
//   a^n = C_n_b C_b_w e_x,  y_v = +a_h (right axle), -a_h (left axle),
//   psi_v = atan2(a_E, a_N) - AxleYaw(axle),  C_n_v = Rz(psi_v),
// with the vehicle level (roll = pitch = 0, as the paper: a Wheel-IMU cannot
// see the vehicle pitch, which is its roll about the axle). It reduces to
// the paper's choice for C_w_b = I and a right axle, holds for any nominal
// axes C_w0_b, both axle directions and mounting angles, and is
// differentiated with the rest (its phi-dependence is the paper's
// delta psi term, generalised).
//
// Difference from the paper's printed delta z_v: the measured speed depends
// on b_g, s_g through omega_ib^b, so the speed row of H gets the extra term
//   d(-v)/d(d_bg) = AxleSign r k_r (C_w_b)_row0 diag(1 ./ (1 + s_g))
// (right axle, C_w_b = I: -r e_x^T, the paper's -r delta omega_x of its
// wheel-speed equation, which its final delta z_v leaves out).
//
// Used by: the EKF in Wheel-IMU mode (every update interval), the smoother
// (ModelCost<WheelNhcModel>), the calibration (installation Jacobian).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "wheelins/factors/cost.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace factors {

struct WheelNhcModel {
  static constexpr int kResidualDim = 3;
  static constexpr int kRowSpeed = 0;
  static constexpr int kRowLateral = 1;
  static constexpr int kRowVertical = 2;

  Vec3 gyro_raw_b = Vec3::Zero();  // averaged raw gyro over the speed window [rad/s]
  Vec3 omega_ie_n = Vec3::Zero();  // Earth rate in n [rad/s]; zero = ignored
  double sigma_speed = 0.05;       // [m/s]
  double sigma_lateral = 0.05;     // [m/s]
  double sigma_vertical = 0.05;    // [m/s]
  bool gyro_compensation = true;   // speed from the corrected (true) or raw (false) gyro
  double road_slope_std = 0.0;     // s [rad]: unmodelled road pitch (0: level roads)
  double speed_for_noise = 0.0;    // V [m/s]: |measured speed| the slope noise scales with
  bool speed_in_wheel_plane = false;  // speed row in the wheel plane (header)
  static constexpr double kMinPlaneSpeed = 1e-3;  // [m/s] below: the level row

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& inst, T* residual) const {
    const Mat3T<T> C_w_b = inst.C_w_b();
    Mat3T<T> C_n_v;
    if (!LevelVehicleFromAxle(x.C_n_b, C_w_b, inst.nominal.axle, &C_n_v)) return false;
    const Vec3T<T> omega_ib_b = CorrectedGyro(gyro_raw_b, x);
    const Vec3T<T> omega_nb_b = BodyRateWrtNav(omega_ib_b, x.C_n_b, omega_ie_n);
    const Vec3T<T> v_wheel_n = x.v_n + x.C_n_b * omega_nb_b.cross(inst.lever_arm_b);
    const Vec3T<T> v_wheel_v = C_n_v.transpose() * v_wheel_n;
    const Vec3T<T> omega_spin_b =
        gyro_compensation ? omega_nb_b
                          : BodyRateWrtNav(Vec3T<T>(gyro_raw_b.cast<T>()), x.C_n_b, omega_ie_n);
    const T speed =
        T(AxleSign(inst.nominal.axle)) * inst.wheel_radius() * (C_w_b * omega_spin_b).x();
    T forward = v_wheel_v.x();
    if (speed_in_wheel_plane) {
      using std::sqrt;
      const T plane2 = v_wheel_v.x() * v_wheel_v.x() + v_wheel_v.z() * v_wheel_v.z();
      if (plane2 > T(kMinPlaneSpeed * kMinPlaneSpeed)) {
        forward = (v_wheel_v.x() < T(0.0) ? T(-1.0) : T(1.0)) * sqrt(plane2);
      }
    }
    residual[kRowSpeed] = forward - speed;
    residual[kRowLateral] = v_wheel_v.y();
    residual[kRowVertical] = v_wheel_v.z();
    return true;
  }

  // [sigma_s', sigma_lateral, sigma_v'] of the header [m/s].
  Vec3 Sigmas() const {
    const double V = std::abs(speed_for_noise);
    const double slope_vertical = V * std::sin(road_slope_std);
    const double slope_speed = speed_in_wheel_plane ? 0.0 : V * (1.0 - std::cos(road_slope_std));
    return Vec3(std::hypot(sigma_speed, slope_speed), sigma_lateral,
                std::hypot(sigma_vertical, slope_vertical));
  }

  Eigen::Matrix3d SqrtInformation() const {
    return Sigmas().cwiseInverse().asDiagonal();
  }

  // Smoother cost over p_n, q_n_b, v_n, bg, sg (cost.h).
  static ceres::CostFunction* Create(const WheelNhcModel& m, const WheelInstallation& inst) {
    return ModelCost<WheelNhcModel>::Create(m, inst);
  }
};

}  // namespace factors
}  // namespace wheelins
