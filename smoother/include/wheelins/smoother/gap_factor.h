// The smoother's factor across a gap in the IMU data (docs/smoother.md,
// "Gaps"): it replaces the IMU factor of an interval that holds a gap
// (ImuData::AfterGap, imu.max_gap). Across a gap the one sample after it
// stands for the whole interval, and a spinning wheel turns by an unknown
// angle meanwhile (14 rad/s over 1.6 s is 22 rad), so a preintegration of
// that sample is no measurement: the IMU factor across a real 1.58 s gap
// integrated 202 m/s into the velocity (sculling term dtheta x dv of 22 rad
// x 15 m/s). What the data still say is the vehicle's motion model, as the
// EKF's re-acquisition states it (ekf/wheel_reacquisition.h,
// wheel_ins_reacquisition.cc): the wheel centre moves with the mean of its
// velocities before and after, the velocity changes by an unknown
// acceleration, the heading turns with the mean of the yaw rates before and
// after, and the wheel angle about the axle is free (the IMU factors after
// the gap give it from gravity, as the EKF's re-acquisition does).
//
// Nodes a (before the gap, t_a) and b (after it, t_b), Dt = t_b - t_a,
// R = C_n_b(q), lever arm l (IMU centre -> wheel centre, b; zero for a body
// IMU), omega the gyro of the node's own sample (b, corrected by the front
// end's IMU errors, rad/s; data, not states), dpsi the heading change
// across the gap (data: that of d1 between the front end's states at a and
// b -- its re-acquisition turns the heading by the mean of the yaw rates
// before the gap and after it, fitted over its window):
//   wheel centre     P = p + R l,  V = v + R (omega x l),  Z = Rz(dpsi)
//   r_p = (P_b - P_a - (V_a + V_b) Dt / 2) / s_p                   (3)
//   r_v = (V_b - Z V_a) / s_v                                       (3)
//   r_d = W (R_b d_k - Z R_a d_k), k = 1, 2                        (3 + 3)
//        (W = diag(1/s_h, 1/s_h, 1/s_tilt): heading and tilt of the
//         direction d_k of b in n)
// with the stds of GapMotion (below, the EKF's re-acquisition values):
//   s_p = a Dt^2 / 2 + d s_yaw,  s_v = a Dt + s_v0,  s_h = s_yaw + s_h0,
//   s_yaw = yaw_rate_std Dt,  d = the distance driven (the front end's
//   speeds x Dt), s_tilt = tilt_std.
// Directions: a wheel IMU d1 = the axle (b), d2 none (weight 0: the rotation
// about the axle is free); a body IMU d1 = the vehicle's y axis, d2 its x
// axis (the whole attitude continues, heading turned by dpsi).
// Residual 12, blocks p_a[3] q_a[4] v_a[3] p_b[3] q_b[4] v_b[3] (factors/cost.h
// storage, ceres::EigenQuaternionManifold); automatic derivatives, checked
// against numeric ones in tests/test_smoother_gaps.cc.
//
// Frames, signs, units: wheelins/core/conventions.h (NED, C_n_b rotates b to
// n, heading clockwise from north about the down axis: Rz).
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>

#include "wheelins/core/rotation.h"
#include "wheelins/core/types.h"

namespace wheelins {
namespace smoother {

// The motion model across a gap: the EKF's re-acquisition stds
// (ekf/src/wheel_ins_reacquisition.cc: kReacqAccelStd, kReacqYawRateStd,
// kReacqTiltStd).
struct GapMotion {
  double accel_std = 1.0;           // [m/s^2] unknown vehicle acceleration in the gap
  double yaw_rate_std = 0.05;       // [rad/s] unknown yaw-rate change in the gap
  double tilt_std = 2.0 * kDegToRad;  // [rad] change of a direction's tilt
  double velocity_floor = 0.05;     // [m/s] s_v0
  double heading_floor = 1e-3;      // [rad] s_h0
};

class GapFactor {
 public:
  static constexpr int kResidualDim = 12;

  struct Data {
    double dt = 0.0;                  // [s] t_b - t_a
    Vec3 lever_arm_b = Vec3::Zero();  // [m]
    Vec3 omega_a_b = Vec3::Zero();    // [rad/s]
    Vec3 omega_b_b = Vec3::Zero();    // [rad/s]
    double heading_change = 0.0;      // [rad] dpsi (graph_factors.h GapHeadingChange)
    Vec3 d1_b = Vec3::UnitX();        // unit
    Vec3 d2_b = Vec3::UnitY();        // unit (used when use_d2)
    bool use_d2 = false;
    double distance = 0.0;            // [m] driven in the gap (front end)
  };

  GapFactor(const Data& data, const GapMotion& motion) : d_(data) {
    const double s_yaw = motion.yaw_rate_std * d_.dt;
    s_p_ = 0.5 * motion.accel_std * d_.dt * d_.dt + d_.distance * s_yaw;
    s_p_ = std::max(s_p_, motion.velocity_floor * d_.dt);
    s_v_ = motion.accel_std * d_.dt + motion.velocity_floor;
    s_h_ = s_yaw + motion.heading_floor;
    s_tilt_ = motion.tilt_std;
  }

  template <typename T>
  bool operator()(const T* p_a, const T* q_a, const T* v_a, const T* p_b, const T* q_b,
                  const T* v_b, T* residual) const {
    using V3 = Vec3T<T>;
    const Mat3T<T> Ra = Eigen::Map<const Eigen::Quaternion<T>>(q_a).normalized().toRotationMatrix();
    const Mat3T<T> Rb = Eigen::Map<const Eigen::Quaternion<T>>(q_b).normalized().toRotationMatrix();
    const V3 l = d_.lever_arm_b.cast<T>();
    const V3 Pa = Eigen::Map<const V3>(p_a) + Ra * l;
    const V3 Pb = Eigen::Map<const V3>(p_b) + Rb * l;
    const V3 Va = Eigen::Map<const V3>(v_a) + Ra * d_.omega_a_b.cross(d_.lever_arm_b).cast<T>();
    const V3 Vb = Eigen::Map<const V3>(v_b) + Rb * d_.omega_b_b.cross(d_.lever_arm_b).cast<T>();
    const Mat3T<T> Z = Rz<T>(T(d_.heading_change));
    Eigen::Map<Eigen::Matrix<T, kResidualDim, 1>> r(residual);
    r.template segment<3>(0) = (Pb - Pa - T(0.5 * d_.dt) * (Va + Vb)) / T(s_p_);
    r.template segment<3>(3) = (Vb - Z * Va) / T(s_v_);
    const V3 w(T(1.0 / s_h_), T(1.0 / s_h_), T(1.0 / s_tilt_));
    const V3 d1 = d_.d1_b.cast<T>(), d2 = d_.d2_b.cast<T>();
    r.template segment<3>(6) = w.cwiseProduct(Rb * d1 - Z * (Ra * d1));
    r.template segment<3>(9) = d_.use_d2 ? V3(w.cwiseProduct(Rb * d2 - Z * (Ra * d2)))
                                         : V3(V3::Zero());
    return true;
  }

  static ceres::CostFunction* Create(const Data& data, const GapMotion& motion) {
    return new ceres::AutoDiffCostFunction<GapFactor, kResidualDim, 3, 4, 3, 3, 4, 3>(
        new GapFactor(data, motion));
  }

  double position_std() const { return s_p_; }
  double velocity_std() const { return s_v_; }
  double heading_std() const { return s_h_; }

 private:
  Data d_;
  double s_p_ = 1.0, s_v_ = 1.0, s_h_ = 1.0, s_tilt_ = 1.0;
};

}  // namespace smoother
}  // namespace wheelins
