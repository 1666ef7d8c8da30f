// Zero-velocity update (ZUPT) for a Wheel-IMU or a body IMU at standstill.
//
// Frames, signs, units: wheelins/core/conventions.h.
//
//   h(x) = v^n (IMU velocity),  z = 0,  r = v^n   (3 rows, not whitened).
//
// Wheel-IMU: the wheel-centre velocity is NOT added as a second constraint.
// At standstill the IMU and the wheel centre are points of one rigid wheel
// at rest, so v_wheel^n = v^n + C_n_b (omega_nb^b x l^b) vanishes with v^n
// as soon as omega_nb^b does; the extra rows would only restate "zero
// angular rate" through a lever arm of a few centimetres (a weak, poorly
// conditioned gyro-bias observation). Zero angular rate is the job of ZIHR
// (zihr.h) and of the static-period bias initialisation.
//
// Used by: the EKF when the stationary detector fires, the smoother.
#pragma once

#include <Eigen/Core>

#include "wheelins/factors/cost.h"

namespace wheelins {
namespace factors {

struct ZuptModel {
  static constexpr int kResidualDim = 3;
  double sigma = 0.01;  // [m/s], per axis

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& /*inst*/,
                  T* residual) const {
    Eigen::Map<Vec3T<T>> r(residual);
    r = x.v_n;
    return true;
  }

  Eigen::Matrix3d SqrtInformation() const {
    return Eigen::Matrix3d::Identity() / sigma;
  }

  static ceres::CostFunction* Create(const ZuptModel& m, const WheelInstallation& inst = {}) {
    return ModelCost<ZuptModel>::Create(m, inst);
  }
};

}  // namespace factors
}  // namespace wheelins
