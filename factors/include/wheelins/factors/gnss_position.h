// GNSS antenna position with a lever arm (the GNSS aiding of both
// estimators: gnss/gnss_source.h registers it as the kind "GNSS position";
// docs/gnss.md).
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// Measurement: the antenna position z = p_ant^n at the GNSS epoch t_g, in
// the local n frame (the fix converted to NED about the run's origin by the
// source), noise sigma per axis (north, east, down). The measurement is
// applied at the IMU sample t >= t_g that reaches the epoch (registry.h), so
// the model predicts the antenna back over dt = t - t_g (< one IMU
// interval) with its velocity: h(x) = p_ant(t) - v_ant dt (at 20 m/s and
// 200 Hz a 10 cm difference otherwise).
//
// Where the antenna is fixed decides the lever arm. With
//   omega_nb^b = CorrectedGyro(gyro_raw_b) - C_b_n omega_ie^n  (model_util.h)
//   kBody     (body IMU; the antenna on the IMU's rigid body):
//             p_ant = p^n + C_n_b l_ant^b
//             v_ant = v^n + C_n_b (omega_nb^b x l_ant^b)
//   kVehicle  (Wheel-IMU; the antenna on the vehicle, which does not spin):
//             p_ant = p^n + C_n_b l^b + C_n_v l_ant^v
//             v_ant = u^n = v^n + C_n_b (omega_nb^b x l^b)  (the wheel
//                     centre's velocity, wheel_nhc.h; the vehicle's turn
//                     rate times l_ant^v is left out: < 5 mm over dt)
//             with l^b the installation's IMU -> wheel-centre lever arm and
//             l_ant^v from the wheel centre (v's origin) to the antenna, in
//             v (x forward, y right, z down). The vehicle frame, all three
//             angles:
//               y^n = -AxleSign(axle) C_n_b C_b_w e_x   (the axle is the
//                     vehicle's y axis: outward is right for a right axle)
//               f   = u^n - (u^n . y^n) y^n            (the wheel centre
//                     moves along the vehicle's x: NHC)
//               x^n = f / |f|                          if |f| >= kMinSpeed
//                     (y^n x e_D) / |y^n x e_D|        else (standing: the
//                     pitch is not seen, the level forward axis is used)
//               z^n = x^n x y^n,   C_n_v = [x^n y^n z^n]
//             So the roll comes from the axle and the pitch from the
//             direction of travel: exact on hills and banked roads while
//             moving. Standing on a slope theta, the residual carries
//             |l_ant^v| sin(theta) (keep it in mind for long lever arms).
// Residual r = p_ant - v_ant dt - z (3 rows, not whitened).
// Degenerate (false): the axle (nearly) vertical (kVehicle).
//
// GnssLeverArmCost: the same model with the antenna lever arm l_ant^v (or
// l_ant^b) as a parameter block, for the calibration against a GNSS
// reference (wheelins_calibrate, docs/calibration.md), which estimates it
// (or holds the block constant): the residual is the model's with
// `lever_arm` replaced by the block (Residual(x, inst, l_ant)). Blocks, in
// order: p_n, q_n_b, v_n, bg, sg, lever_arm_b, mount, radius_scale
// (cost.h), antenna_lever_arm[3]; whitened by SqrtInformation().
//
// Used by: the EKF and both smoothers (gnss/gnss_source.h), the calibration.
#pragma once

#include <Eigen/Core>

#include <cmath>

#include "wheelins/factors/cost.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace factors {

struct GnssPositionModel {
  static constexpr int kResidualDim = 3;
  // Below this speed of travel [m/s] the vehicle's pitch is not taken from
  // the direction of travel (kVehicle).
  static constexpr double kMinSpeed = 0.3;
  enum class LeverArmFrame { kBody, kVehicle };

  Vec3 p_ant_n = Vec3::Zero();      // measured antenna position in n [m]
  LeverArmFrame frame = LeverArmFrame::kBody;
  Vec3 lever_arm = Vec3::Zero();    // l_ant^b (kBody) or l_ant^v (kVehicle) [m]
  Vec3 sigma = Vec3::Constant(1.0);  // [m], north, east, down
  Vec3 gyro_raw_b = Vec3::Zero();    // the raw gyro of the IMU sample [rad/s]
  Vec3 omega_ie_n = Vec3::Zero();    // Earth rate in n [rad/s]; zero = ignored
  double dt = 0.0;                   // t (IMU sample) - t_g (GNSS epoch) [s]

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& inst, T* residual) const {
    return Residual(x, inst, Vec3T<T>(lever_arm.cast<T>()), residual);
  }

  // The residual with the antenna lever arm `l_ant` in place of `lever_arm`
  // (GnssLeverArmCost).
  template <typename T>
  bool Residual(const ModelState<T>& x, const ModelInstallation<T>& inst, const Vec3T<T>& l_ant,
                T* residual) const {
    const Vec3T<T> omega_nb_b = BodyRateWrtNav(CorrectedGyro(gyro_raw_b, x), x.C_n_b, omega_ie_n);
    Vec3T<T> p_ant;
    Vec3T<T> v_ant;
    if (frame == LeverArmFrame::kBody) {
      p_ant = x.p_n + x.C_n_b * l_ant;
      v_ant = x.v_n + x.C_n_b * omega_nb_b.cross(l_ant);
    } else {
      Mat3T<T> C_n_v;
      v_ant = x.v_n + x.C_n_b * omega_nb_b.cross(inst.lever_arm_b);
      if (!VehicleFrame(x.C_n_b, inst, v_ant, &C_n_v)) return false;
      p_ant = x.p_n + x.C_n_b * inst.lever_arm_b + C_n_v * l_ant;
    }
    Eigen::Map<Vec3T<T>> r(residual);
    r = p_ant - v_ant * T(dt) - p_ant_n.cast<T>();
    return true;
  }

  // C_n_v from the axle and the wheel centre's velocity u^n (header).
  template <typename T>
  static bool VehicleFrame(const Mat3T<T>& C_n_b, const ModelInstallation<T>& inst,
                           const Vec3T<T>& u_n, Mat3T<T>* C_n_v) {
    using std::sqrt;
    const Vec3T<T> y =
        T(-AxleSign(inst.nominal.axle)) * (C_n_b * Vec3T<T>(inst.C_w_b().row(0).transpose()));
    const double horizontal2 =
        ScalarPart(y.x()) * ScalarPart(y.x()) + ScalarPart(y.y()) * ScalarPart(y.y());
    if (horizontal2 < kMinAxleHorizontalNorm * kMinAxleHorizontalNorm) return false;
    const Vec3T<T> f = u_n - u_n.dot(y) * y;
    const double f2 = ScalarPart(f.x()) * ScalarPart(f.x()) +
                      ScalarPart(f.y()) * ScalarPart(f.y()) +
                      ScalarPart(f.z()) * ScalarPart(f.z());
    Vec3T<T> xv;
    if (f2 >= kMinSpeed * kMinSpeed) {
      xv = f / sqrt(f.squaredNorm());
    } else {
      const Vec3T<T> level = y.cross(Vec3T<T>(T(0.0), T(0.0), T(1.0)));
      xv = level / sqrt(level.squaredNorm());
    }
    C_n_v->col(0) = xv;
    C_n_v->col(1) = y;
    C_n_v->col(2) = xv.cross(y);
    return true;
  }

  Eigen::Matrix3d SqrtInformation() const { return sigma.cwiseInverse().asDiagonal(); }

  static ceres::CostFunction* Create(const GnssPositionModel& m, const WheelInstallation& inst) {
    return ModelCost<GnssPositionModel>::Create(m, inst);
  }
};

// Size and index of the antenna lever-arm block of GnssLeverArmCost.
constexpr int kSizeAntennaLever = 3;
constexpr int kBlockAntennaLever = kBlockRadiusScale + 1;

// The model with the installation blocks and the antenna lever arm free
// (header comment).
class GnssLeverArmCost {
 public:
  GnssLeverArmCost(const GnssPositionModel& model, const WheelInstallation& nominal)
      : model_(model), nominal_(nominal) {}

  template <typename T>
  bool operator()(const T* p_n, const T* q_n_b, const T* v_n, const T* bg, const T* sg,
                  const T* lever_arm_b, const T* mount, const T* radius_scale,
                  const T* antenna_lever_arm, T* residual) const {
    const ModelState<T> x = StateFromBlocks(p_n, q_n_b, v_n, bg, sg);
    const ModelInstallation<T> inst =
        InstallationFromBlocks(nominal_, lever_arm_b, mount, radius_scale);
    Vec3T<T> r;
    if (!model_.Residual(x, inst, Vec3T<T>(Eigen::Map<const Vec3T<T>>(antenna_lever_arm)),
                         r.data())) {
      return false;
    }
    Eigen::Map<Vec3T<T>> whitened(residual);
    whitened = model_.SqrtInformation().cast<T>() * r;
    return true;
  }

  static ceres::CostFunction* Create(const GnssPositionModel& model,
                                     const WheelInstallation& nominal) {
    return new ceres::AutoDiffCostFunction<GnssLeverArmCost, GnssPositionModel::kResidualDim,
                                           kSizePos, kSizeQuat, kSizeVel, kSizeBg, kSizeSg,
                                           kSizeLever, kSizeMount, kSizeRadiusScale,
                                           kSizeAntennaLever>(new GnssLeverArmCost(model, nominal));
  }

 private:
  GnssPositionModel model_;
  WheelInstallation nominal_;
};

}  // namespace factors
}  // namespace wheelins
