// GNSS antenna position with a lever arm (no estimator uses it yet: the
// GNSS issue registers it as a measurement kind, docs/adding_a_factor.md).
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// Measurement: the antenna position z = p_ant^n in the local n frame (the
// fix converted to NED about the start point by the caller), noise sigma per
// axis (north, east, down).
// Where the antenna is fixed decides the lever arm:
//   kBody     (body IMU; antenna on the same rigid body as the IMU)
//             h(x) = p^n + C_n_b l_ant^b
//   kVehicle  (Wheel-IMU; the antenna is on the vehicle, which does not spin)
//             h(x) = p^n + C_n_b l^b + C_n_v l_ant^v
//             with l^b the installation's IMU -> wheel-centre lever arm and
//             C_n_v the level vehicle frame from the axle (model_util.h,
//             wheel_nhc.h): l_ant^v is from the wheel centre (v origin) to
//             the antenna, in v. The level assumption puts the vehicle pitch
//             error times |l_ant^v| into the residual: keep l_ant^v short or
//             inflate sigma on slopes.
// Residual r = h(x) - z (3 rows, not whitened).
//
// Used by: the EKF (optional GNSS aiding), the smoother, the calibration.
#pragma once

#include <Eigen/Core>

#include "wheelins/factors/cost.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace factors {

struct GnssPositionModel {
  static constexpr int kResidualDim = 3;
  enum class LeverArmFrame { kBody, kVehicle };

  Vec3 p_ant_n = Vec3::Zero();      // measured antenna position in n [m]
  LeverArmFrame frame = LeverArmFrame::kBody;
  Vec3 lever_arm = Vec3::Zero();    // l_ant^b (kBody) or l_ant^v (kVehicle) [m]
  Vec3 sigma = Vec3::Constant(1.0);  // [m], north, east, down

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& inst, T* residual) const {
    Vec3T<T> p_ant = x.p_n;
    if (frame == LeverArmFrame::kBody) {
      p_ant += x.C_n_b * lever_arm.cast<T>();
    } else {
      Mat3T<T> C_n_v;
      if (!LevelVehicleFromAxle(x.C_n_b, inst.C_w_b(), inst.nominal.axle, &C_n_v)) return false;
      p_ant += x.C_n_b * inst.lever_arm_b + C_n_v * lever_arm.cast<T>();
    }
    Eigen::Map<Vec3T<T>> r(residual);
    r = p_ant - p_ant_n.cast<T>();
    return true;
  }

  Eigen::Matrix3d SqrtInformation() const { return sigma.cwiseInverse().asDiagonal(); }

  static ceres::CostFunction* Create(const GnssPositionModel& m, const WheelInstallation& inst) {
    return ModelCost<GnssPositionModel>::Create(m, inst);
  }
};

}  // namespace factors
}  // namespace wheelins
