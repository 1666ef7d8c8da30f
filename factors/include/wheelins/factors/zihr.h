// Zero integrated heading rate (ZIHR): while the vehicle stands still, the
// heading of a horizontal-ish direction fixed in the IMU stays at the value
// held at the start of the stationary period (paper Section III-B, end).
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// Direction d^b (unit or not; only its horizontal projection matters):
//   kAxle     the axle, d^b = C_b_w e_x = C_w_b^T e_x with the installation's
//             mounting angles (Wheel-IMU; the IMU roll about the axle is the
//             wheel angle, so the axle is the direction whose heading is
//             meaningful),
//   kFixed    a given d^b, e.g. the vehicle x axis C_b_v e_x of a body IMU.
//   d^n = C_n_b d^b,  psi_d = atan2(d_E, d_N),
//   r = wrap_(-pi, pi](psi_d - psi_held)      (1 row, not whitened).
// psi_held is usually HeadingOfDirection() of the state at the start of the
// stationary period. Returns false when d^n is (nearly) vertical.
//
// Used by: the EKF when the stationary detector fires, the smoother.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "wheelins/factors/cost.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace factors {

struct ZihrModel {
  static constexpr int kResidualDim = 1;
  enum class Direction { kAxle, kFixed };

  Direction direction = Direction::kAxle;
  Vec3 direction_b = Vec3::UnitX();  // d^b for kFixed
  double heading_held = 0.0;         // psi_held [rad]
  double sigma = 0.1 * kDegToRad;    // [rad]

  template <typename T>
  Vec3T<T> DirectionInBody(const ModelInstallation<T>& inst) const {
    if (direction == Direction::kAxle) return inst.C_w_b().row(0).transpose();  // C_b_w e_x
    return direction_b.cast<T>();
  }

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& inst, T* residual) const {
    using std::atan2;
    const Vec3T<T> d_n = x.C_n_b * DirectionInBody(inst);
    const double h0 = ScalarPart(d_n.x());
    const double h1 = ScalarPart(d_n.y());
    const double d_norm2 = ScalarPart(d_n.squaredNorm());
    if (h0 * h0 + h1 * h1 < kMinAxleHorizontalNorm * kMinAxleHorizontalNorm * d_norm2) {
      return false;
    }
    residual[0] = WrapAngleResidual(T(atan2(d_n.y(), d_n.x())) - T(heading_held));
    return true;
  }

  // psi_d of a double state: the value to hold at the start of a stop.
  double HeadingOfDirection(const NavState& s, const WheelInstallation& inst) const {
    const ModelInstallation<double> q = ModelInstallation<double>::FromInstallation(inst);
    const Vec3 d_n = s.C_n_b() * DirectionInBody(q);
    return std::atan2(d_n.y(), d_n.x());
  }

  Eigen::Matrix<double, 1, 1> SqrtInformation() const {
    return Eigen::Matrix<double, 1, 1>::Constant(1.0 / sigma);
  }

  static ceres::CostFunction* Create(const ZihrModel& m, const WheelInstallation& inst) {
    return ModelCost<ZihrModel>::Create(m, inst);
  }
};

}  // namespace factors
}  // namespace wheelins
