// Two wheel IMUs on one axle of a rigid vehicle (the several-wheel runs:
// smoother/vehicle_batch.h; docs/vehicle.md). A "pair" model: it touches the
// states of two IMUs, A and B, each with its own installation
// (model_state.h), through the adapter PairModelCost below.
//
// Frames, signs, units: wheelins/core/conventions.h. The vehicle frame v of
// a several-IMU run has its origin at the rear axle centre; wheel i's centre
// is at p^v_i (forward-right-down, m). Both wheels here are on one axle and
// not steered: p^v_B - p^v_A = [0, d, 0] (d = +track width for A left and
// B right).
//
// For each wheel i (state p_i, C_n_b_i, v_i; installation l_i, C_w_b_i,
// axle direction a_i):
//   c_i = p_i + C_n_b_i l_i                    wheel centre in n
//   y_i = -AxleSign(a_i) C_n_b_i C_b_w_i e_x   the vehicle's y axis (right)
//                                              as wheel i sees it: its
//                                              axle, outward to the right
//                                              for a right axle (as in
//                                              gnss_position.h)
// The nodes of the two chains are at epochs t_A and t_B (each IMU's own
// update clock); wheel B is moved to t_A with its velocity, dt = t_B - t_A
// (|dt| is at most one IMU sample when the update clocks share an anchor;
// the IMU's velocity stands for the wheel centre's: omega x l dt < 1 mm).
// Residual (6 rows, not whitened):
//   r_p = (c_B - v_B dt) - c_A - d (y_A + y_B) / 2    the centres a track
//                                                     width apart along the
//                                                     common axle [m]
//   r_a = y_B - y_A                                   the axles parallel
//                                                     (common heading and
//                                                     roll; rank 2) [-]
// Noise: sigma_p per axis [m] (tyre and suspension deflection), sigma_a
// [rad] (camber and toe changes). The pitch of each wheel is its spin and
// is not tied; the vehicle's pitch is in both chains' wheel-speed/NHC rows.
//
// What the tie adds beyond averaging two wheels: the wheel centres' common
// axle turns by the difference of the two wheels' travel over the track
// width (differential odometry), a heading reference independent of both
// gyros' in-plane scale errors, while r_a makes the two heading estimates
// one.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>

#include "wheelins/factors/cost.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace factors {

struct RigidAxleModel {
  static constexpr int kResidualDim = 6;
  double d = 0.0;        // (p^v_B - p^v_A).y [m]
  double dt = 0.0;       // t_B - t_A [s]
  double sigma_p = 0.02;  // [m]
  double sigma_a = 0.01;  // [rad]

  template <typename T>
  static Vec3T<T> AxleRight(const ModelState<T>& x, const ModelInstallation<T>& inst) {
    return T(-AxleSign(inst.nominal.axle)) * (x.C_n_b * Vec3T<T>(inst.C_w_b().row(0).transpose()));
  }

  template <typename T>
  bool operator()(const ModelState<T>& a, const ModelInstallation<T>& ia, const ModelState<T>& b,
                  const ModelInstallation<T>& ib, T* residual) const {
    return Residual(a, ia, b, ib, T(d), residual);
  }
  // The same with d given (RigidAxleTrackCost: d = side * track width, the
  // track width a parameter block).
  template <typename T>
  bool Residual(const ModelState<T>& a, const ModelInstallation<T>& ia, const ModelState<T>& b,
                const ModelInstallation<T>& ib, const T& d_ab, T* residual) const {
    const Vec3T<T> c_a = a.p_n + a.C_n_b * ia.lever_arm_b;
    const Vec3T<T> c_b = b.p_n + b.C_n_b * ib.lever_arm_b;
    const Vec3T<T> y_a = AxleRight(a, ia), y_b = AxleRight(b, ib);
    Eigen::Map<Vec3T<T>> r_p(residual), r_a(residual + 3);
    r_p = (c_b - b.v_n * T(dt)) - c_a - T(0.5) * d_ab * (y_a + y_b);
    r_a = y_b - y_a;
    return true;
  }

  Eigen::Matrix<double, kResidualDim, kResidualDim> SqrtInformation() const {
    Eigen::Matrix<double, kResidualDim, 1> w;
    w << Vec3::Constant(1.0 / sigma_p), Vec3::Constant(1.0 / sigma_a);
    return w.asDiagonal();
  }
};

// The noise and the pairing of the rigid-axle ties of a several-IMU run
// (the EKF's, ekf/vehicle_ekf.h; the batch's RigidTieOptions,
// smoother/vehicle_batch.h, holds the same members and can alias this).
struct RigidTieOptions {
  double position_std = 0.1;          // [m] per axis (sigma_p)
  double axle_std = 2.0 * kDegToRad;  // [rad] (sigma_a)
  double max_lag = 0.02;              // [s] epochs further apart are not tied
};

// Cost of a pair model over the navigation blocks of two nodes, A's then
// B's (each p_n, q_n_b, v_n, bg, sg as in ModelCost), both installations
// held constant. A pair model has
//   template <typename T>
//   bool operator()(const ModelState<T>& a, const ModelInstallation<T>& ia,
//                   const ModelState<T>& b, const ModelInstallation<T>& ib,
//                   T* residual) const;
// kResidualDim and SqrtInformation(), as a one-node model.
template <class Model>
class PairModelCost {
 public:
  PairModelCost(const Model& model, const WheelInstallation& a, const WheelInstallation& b)
      : model_(model), a_(a), b_(b) {}

  template <typename T>
  bool operator()(const T* p_a, const T* q_a, const T* v_a, const T* bg_a, const T* sg_a,
                  const T* p_b, const T* q_b, const T* v_b, const T* bg_b, const T* sg_b,
                  T* residual) const {
    constexpr int kR = Model::kResidualDim;
    Eigen::Matrix<T, kR, 1> r;
    if (!model_(StateFromBlocks(p_a, q_a, v_a, bg_a, sg_a), ModelInstallation<T>::FromInstallation(a_),
                StateFromBlocks(p_b, q_b, v_b, bg_b, sg_b), ModelInstallation<T>::FromInstallation(b_),
                r.data())) {
      return false;
    }
    Eigen::Map<Eigen::Matrix<T, kR, 1>> whitened(residual);
    whitened = model_.SqrtInformation().template cast<T>() * r;
    return true;
  }

  static ceres::CostFunction* Create(const Model& model, const WheelInstallation& a,
                                     const WheelInstallation& b) {
    return new ceres::AutoDiffCostFunction<PairModelCost, Model::kResidualDim, kSizePos, kSizeQuat,
                                           kSizeVel, kSizeBg, kSizeSg, kSizePos, kSizeQuat,
                                           kSizeVel, kSizeBg, kSizeSg>(
        new PairModelCost(model, a, b));
  }

 private:
  Model model_;
  WheelInstallation a_, b_;
};

// The rigid axle with the track width as a parameter block (the several-IMU
// batch estimates it: a track width 2 cm off scales the differential
// odometry's yaw rate by 1.4 % on a 1.4 m track). Blocks: p_n, q_n_b, v_n of
// A, the same of B, track[1] [m] (> 0); d = side * track, side = sign of
// (p^v_B - p^v_A).y. The installations are constants.
class RigidAxleTrackCost {
 public:
  RigidAxleTrackCost(const RigidAxleModel& model, double side, const WheelInstallation& a,
                     const WheelInstallation& b)
      : model_(model), side_(side), a_(a), b_(b) {}

  template <typename T>
  bool operator()(const T* p_a, const T* q_a, const T* v_a, const T* p_b, const T* q_b,
                  const T* v_b, const T* track, T* residual) const {
    constexpr int kR = RigidAxleModel::kResidualDim;
    const T zero[3] = {T(0), T(0), T(0)};
    Eigen::Matrix<T, kR, 1> r;
    if (!model_.Residual(StateFromBlocks(p_a, q_a, v_a, zero, zero),
                         ModelInstallation<T>::FromInstallation(a_),
                         StateFromBlocks(p_b, q_b, v_b, zero, zero),
                         ModelInstallation<T>::FromInstallation(b_), T(side_) * track[0],
                         r.data())) {
      return false;
    }
    Eigen::Map<Eigen::Matrix<T, kR, 1>> whitened(residual);
    whitened = model_.SqrtInformation().template cast<T>() * r;
    return true;
  }

  static ceres::CostFunction* Create(const RigidAxleModel& model, double side,
                                     const WheelInstallation& a, const WheelInstallation& b) {
    return new ceres::AutoDiffCostFunction<RigidAxleTrackCost, RigidAxleModel::kResidualDim,
                                           kSizePos, kSizeQuat, kSizeVel, kSizePos, kSizeQuat,
                                           kSizeVel, 1>(new RigidAxleTrackCost(model, side, a, b));
  }

 private:
  RigidAxleModel model_;
  double side_;
  WheelInstallation a_, b_;
};

}  // namespace factors
}  // namespace wheelins
