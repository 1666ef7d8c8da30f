// A toy measurement added from outside the estimators (docs/adding_a_factor.md,
// step 1): a barometric height of the wheel centre.
//
//   h(x) = -(p^n + C_n_b l^b)_z       (the wheel centre's height above the
//                                       origin of n; n is NED, l^b the lever
//                                       arm IMU -> wheel centre)
//   z    = the barometer's height [m]
//   r    = h(x) - z                   (1 row, not whitened)
//   S    = 1 / sigma                  (square-root information)
//
// A real barometer's bias (a random walk) would be a state block of its
// own, which the estimators do not carry yet (frontend/measurement.h, "Not
// yet"); this toy's heights are unbiased.
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <Eigen/Core>

#include "wheelins/factors/model_state.h"

namespace wheelins {
namespace extension {

// [docs:model]
struct BaroHeightModel {
  static constexpr int kResidualDim = 1;
  double height = 0.0;  // [m] measured height of the wheel centre
  double sigma = 0.1;   // [m]

  template <typename T>
  bool operator()(const factors::ModelState<T>& x, const factors::ModelInstallation<T>& inst,
                  T* residual) const {
    const Vec3T<T> p_wheel_n = x.p_n + x.C_n_b * inst.lever_arm_b;
    residual[0] = -p_wheel_n.z() - T(height);
    return true;
  }

  Eigen::Matrix<double, 1, 1> SqrtInformation() const {
    return Eigen::Matrix<double, 1, 1>::Constant(1.0 / sigma);
  }
};
// [docs:model]

}  // namespace extension
}  // namespace wheelins
