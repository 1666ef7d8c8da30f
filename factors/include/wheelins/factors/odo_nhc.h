// Body (chassis) IMU + external odometer: forward speed + non-holonomic
// constraints, the paper's ODO/INS baseline.
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// Measurement: the odometer speed v_odo of the vehicle reference point (the
// v-frame origin, usually the rear axle centre), and the raw gyro averaged
// over the same window, omega~^b (for the lever-arm term). With
//   omega_ib^b = (omega~^b - b_g) ./ (1 + s_g),
//   omega_nb^b = omega_ib^b - C_b_n omega_ie^n,
// the predicted velocity of the odometer point in v is
//   h(x) = C_v_b C_b_n ( v^n + C_n_b (omega_nb^b x l_odo^b) ),
// with C_v_b and l_odo^b (IMU centre -> odometer point, in b) from
// BodyInstallation (types.h), held by the model; the measured one is
//   z = [v_odo, 0, 0]^T.
// Residual r = h(x) - z, rows [speed, lateral, vertical], not whitened.
// Unlike the Wheel-IMU model, the vehicle attitude here is the body attitude
// (C_n_v = C_n_b C_b_v), pitch included. The wheel installation passed to
// the model is not used (its Jacobian is zero).
//
// Used by: the EKF in ODO/INS mode, the smoother (ModelCost<OdoNhcModel>).
#pragma once

#include <Eigen/Core>

#include "wheelins/factors/cost.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace factors {

struct OdoNhcModel {
  static constexpr int kResidualDim = 3;
  static constexpr int kRowSpeed = 0;
  static constexpr int kRowLateral = 1;
  static constexpr int kRowVertical = 2;

  double speed = 0.0;              // odometer speed [m/s]
  Vec3 gyro_raw_b = Vec3::Zero();  // averaged raw gyro [rad/s]
  Vec3 omega_ie_n = Vec3::Zero();  // Earth rate in n [rad/s]; zero = ignored
  BodyInstallation body;           // C_v_b, lever arm to the odometer point
  double sigma_speed = 0.05;       // [m/s]
  double sigma_lateral = 0.05;     // [m/s]
  double sigma_vertical = 0.05;    // [m/s]

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& /*inst*/,
                  T* residual) const {
    const Vec3T<T> omega_ib_b = CorrectedGyro(gyro_raw_b, x);
    const Vec3T<T> omega_nb_b = BodyRateWrtNav(omega_ib_b, x.C_n_b, omega_ie_n);
    const Vec3T<T> v_odo_n =
        x.v_n + x.C_n_b * omega_nb_b.cross(body.lever_arm_b.cast<T>());
    const Vec3T<T> v_odo_v = body.C_v_b.cast<T>() * (x.C_n_b.transpose() * v_odo_n);
    residual[kRowSpeed] = v_odo_v.x() - T(speed);
    residual[kRowLateral] = v_odo_v.y();
    residual[kRowVertical] = v_odo_v.z();
    return true;
  }

  Eigen::Matrix3d SqrtInformation() const {
    return Vec3(1.0 / sigma_speed, 1.0 / sigma_lateral, 1.0 / sigma_vertical).asDiagonal();
  }

  static ceres::CostFunction* Create(const OdoNhcModel& m, const WheelInstallation& inst = {}) {
    return ModelCost<OdoNhcModel>::Create(m, inst);
  }
};

}  // namespace factors
}  // namespace wheelins
