// Ceres cost functions for the smoother, built from any measurement model
// (model_state.h) by one adapter, so that each model is written once.
//
// Parameter blocks (in this order), all double arrays:
//   p_n[3]    IMU position in n [m]
//   q_n_b[4]  IMU attitude, Eigen storage (x, y, z, w), rotates b to n; use
//             ceres::EigenQuaternionManifold, whose Plus is the LEFT
//             perturbation q <- [cos|d|, sin|d| d/|d|] (x) q, i.e.
//             C_n_b <- Exp(2 d) C_n_b: the tangent d is half the EKF's phi
//             (error_state.h). The model sees C_n_b = q.toRotationMatrix().
//   v_n[3]    IMU velocity in n [m/s]
//   bg[3]     gyro bias [rad/s]
//   sg[3]     gyro scale factor [-]  (set the block constant if not estimated)
// ModelCostWithInstallation appends the calibration blocks
//   lever_arm_b[3]  IMU centre -> wheel centre in b [m]
//   mount[2]        [mount_pitch d_theta, mount_heading d_psi] [rad]
//   radius_scale[1] wheel radius = radius_scale * nominal radius [-]
// The accelerometer errors ba, sa are not blocks: no model uses the
// accelerometer (they are zero in the ModelState the model sees).
//
// Residual: S (h(x) - z), S = model.SqrtInformation() (whitened, unlike the
// model's own residual), so that the smoother's cost is 1/2 |S r|^2.
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "wheelins/factors/model_state.h"

namespace wheelins {
namespace factors {

// Parameter-block indices of ModelCost / ModelCostWithInstallation.
constexpr int kBlockPos = 0;
constexpr int kBlockQuat = 1;
constexpr int kBlockVel = 2;
constexpr int kBlockBg = 3;
constexpr int kBlockSg = 4;
constexpr int kBlockLever = 5;
constexpr int kBlockMount = 6;
constexpr int kBlockRadiusScale = 7;
// Block sizes.
constexpr int kSizePos = 3;
constexpr int kSizeQuat = 4;
constexpr int kSizeVel = 3;
constexpr int kSizeBg = 3;
constexpr int kSizeSg = 3;
constexpr int kSizeLever = 3;
constexpr int kSizeMount = 2;
constexpr int kSizeRadiusScale = 1;
// Entries of the mount block.
constexpr int kMountPitch = 0;
constexpr int kMountHeading = 1;

// The ModelState<T> of the navigation blocks (ba = sa = 0, no gyro
// non-orthogonality: the smoother does not model it).
template <typename T>
ModelState<T> StateFromBlocks(const T* p_n, const T* q_n_b, const T* v_n, const T* bg,
                              const T* sg) {
  ModelState<T> x;
  x.p_n = Eigen::Map<const Vec3T<T>>(p_n);
  x.C_n_b = Eigen::Map<const Eigen::Quaternion<T>>(q_n_b).toRotationMatrix();
  x.v_n = Eigen::Map<const Vec3T<T>>(v_n);
  x.bg = Eigen::Map<const Vec3T<T>>(bg);
  x.sg = Eigen::Map<const Vec3T<T>>(sg);
  x.ba = Vec3T<T>::Zero();
  x.sa = Vec3T<T>::Zero();
  return x;
}

// The ModelInstallation<T> of the calibration blocks over the nominal
// installation (C_w0_b, axle direction, nominal radius).
template <typename T>
ModelInstallation<T> InstallationFromBlocks(const WheelInstallation& nominal, const T* lever_arm_b,
                                            const T* mount, const T* radius_scale) {
  ModelInstallation<T> inst = ModelInstallation<T>::FromInstallation(nominal);
  inst.lever_arm_b = Eigen::Map<const Vec3T<T>>(lever_arm_b);
  inst.mount_pitch = mount[kMountPitch];
  inst.mount_heading = mount[kMountHeading];
  inst.radius_scale = radius_scale[0];
  return inst;
}

template <class Model, typename T>
bool WhitenedResidual(const Model& model, const ModelState<T>& x,
                      const ModelInstallation<T>& inst, T* residual) {
  constexpr int kR = Model::kResidualDim;
  Eigen::Matrix<T, kR, 1> r;
  if (!model(x, inst, r.data())) return false;
  Eigen::Map<Eigen::Matrix<T, kR, 1>> whitened(residual);
  whitened = model.SqrtInformation().template cast<T>() * r;
  return true;
}

// Cost over the navigation blocks; the installation is held constant.
template <class Model>
class ModelCost {
 public:
  ModelCost(const Model& model, const WheelInstallation& installation)
      : model_(model), installation_(installation) {}

  template <typename T>
  bool operator()(const T* p_n, const T* q_n_b, const T* v_n, const T* bg, const T* sg,
                  T* residual) const {
    const ModelState<T> x = StateFromBlocks(p_n, q_n_b, v_n, bg, sg);
    const ModelInstallation<T> inst = ModelInstallation<T>::FromInstallation(installation_);
    return WhitenedResidual(model_, x, inst, residual);
  }

  static ceres::CostFunction* Create(const Model& model, const WheelInstallation& installation) {
    return new ceres::AutoDiffCostFunction<ModelCost, Model::kResidualDim, kSizePos, kSizeQuat,
                                           kSizeVel, kSizeBg, kSizeSg>(
        new ModelCost(model, installation));
  }

 private:
  Model model_;
  WheelInstallation installation_;
};

// Cost over the navigation blocks and the calibration blocks; the nominal
// installation (C_w0_b, axle direction, nominal radius) stays constant.
template <class Model>
class ModelCostWithInstallation {
 public:
  ModelCostWithInstallation(const Model& model, const WheelInstallation& nominal)
      : model_(model), nominal_(nominal) {}

  template <typename T>
  bool operator()(const T* p_n, const T* q_n_b, const T* v_n, const T* bg, const T* sg,
                  const T* lever_arm_b, const T* mount, const T* radius_scale,
                  T* residual) const {
    const ModelState<T> x = StateFromBlocks(p_n, q_n_b, v_n, bg, sg);
    const ModelInstallation<T> inst =
        InstallationFromBlocks(nominal_, lever_arm_b, mount, radius_scale);
    return WhitenedResidual(model_, x, inst, residual);
  }

  static ceres::CostFunction* Create(const Model& model, const WheelInstallation& nominal) {
    return new ceres::AutoDiffCostFunction<ModelCostWithInstallation, Model::kResidualDim,
                                           kSizePos, kSizeQuat, kSizeVel, kSizeBg, kSizeSg,
                                           kSizeLever, kSizeMount, kSizeRadiusScale>(
        new ModelCostWithInstallation(model, nominal));
  }

 private:
  Model model_;
  WheelInstallation nominal_;
};

}  // namespace factors
}  // namespace wheelins
