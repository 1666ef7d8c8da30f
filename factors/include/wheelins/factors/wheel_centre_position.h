// Wheel-centre position from an external reference trajectory (the
// calibration's reference factor, wheelins_calibrate, docs/calibration.md).
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// Measurement: the reference position of the wheel centre (the v-frame
// origin), z = p_ref^n, in local NED axes, at the node time t (the caller
// interpolates the reference there), with its velocity zdot = v_ref^n (from
// the same interpolation; only used with a time offset) and the noise sigma
// per axis (north, east, down).
//
// WheelCentrePositionModel, an ordinary model of the shared layer
// (model_state.h): the reference already in the run's n frame and on the
// IMU clock,
//   h(x) = p^n + C_n_b l^b      (l^b: IMU centre -> wheel centre, the
//                                installation's lever arm; a calibration
//                                block in ModelCostWithInstallation)
//   r = h(x) - z                (3 rows, not whitened).
//
// ReferencePositionCost, its Ceres cost for a reference in a frame of its
// own: a reference puts its origin wherever it likes (e.g. its first point)
// and runs on its own clock, so two more blocks are estimated with the
// installation:
//   o^n[3]   the run's origin in the reference's (NED) axes: p_ref = p_run + o,
//   t_d[1]   the reference clock's offset: reference time + t_d = IMU time,
// and to first order in t_d (|zdot t_d| small against the noise; the
// calibration re-interpolates z at t - t_d between solves when t_d is
// large),
//   p_ref(t - t_d) = z(t) - zdot(t) t_d,
//   r = h(x) - (z - zdot t_d - o) = model residual + zdot t_d + o,
// whitened by SqrtInformation(). Blocks, in order: p_n, q_n_b, v_n, bg, sg,
// lever_arm_b, mount, radius_scale (cost.h), origin_offset[3],
// time_offset[1]. The offset is linear and enters every node alike, so it
// is observable from the reference alone; the axes must be NED (a rotated
// reference is a yaw misfit the calibration reports, not a block).
//
// Used by: the calibration (smoother/calibration), the smoother with a
// wheel-centre reference.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>

#include "wheelins/factors/cost.h"

namespace wheelins {
namespace factors {

// Sizes of the two reference blocks of ReferencePositionCost.
constexpr int kSizeOriginOffset = 3;
constexpr int kSizeTimeOffset = 1;
// Their indices, after the calibration blocks of cost.h.
constexpr int kBlockOriginOffset = kBlockRadiusScale + 1;
constexpr int kBlockTimeOffset = kBlockOriginOffset + 1;

struct WheelCentrePositionModel {
  static constexpr int kResidualDim = 3;

  Vec3 p_ref_n = Vec3::Zero();       // z: reference wheel-centre position [m]
  Vec3 v_ref_n = Vec3::Zero();       // zdot: its velocity [m/s] (time offset only)
  Vec3 sigma = Vec3::Constant(0.02);  // [m], north, east, down

  template <typename T>
  bool operator()(const ModelState<T>& x, const ModelInstallation<T>& inst, T* residual) const {
    Eigen::Map<Vec3T<T>> r(residual);
    r = x.p_n + x.C_n_b * inst.lever_arm_b - p_ref_n.cast<T>();
    return true;
  }

  Eigen::Matrix3d SqrtInformation() const { return sigma.cwiseInverse().asDiagonal(); }

  // Smoother cost over p_n, q_n_b, v_n, bg, sg (cost.h), the reference in n.
  static ceres::CostFunction* Create(const WheelCentrePositionModel& m,
                                     const WheelInstallation& inst) {
    return ModelCost<WheelCentrePositionModel>::Create(m, inst);
  }
};

// The model with the installation blocks free and the reference's origin
// offset and clock offset as blocks (header comment).
class ReferencePositionCost {
 public:
  ReferencePositionCost(const WheelCentrePositionModel& model, const WheelInstallation& nominal)
      : model_(model), inner_(model, nominal) {}

  template <typename T>
  bool operator()(const T* p_n, const T* q_n_b, const T* v_n, const T* bg, const T* sg,
                  const T* lever_arm_b, const T* mount, const T* radius_scale,
                  const T* origin_offset, const T* time_offset, T* residual) const {
    if (!inner_(p_n, q_n_b, v_n, bg, sg, lever_arm_b, mount, radius_scale, residual)) {
      return false;
    }
    const Eigen::Matrix3d S = model_.SqrtInformation();
    const Vec3T<T> shift =
        model_.v_ref_n.cast<T>() * time_offset[0] + Eigen::Map<const Vec3T<T>>(origin_offset);
    Eigen::Map<Vec3T<T>> r(residual);
    r += S.cast<T>() * shift;
    return true;
  }

  static ceres::CostFunction* Create(const WheelCentrePositionModel& model,
                                     const WheelInstallation& nominal) {
    return new ceres::AutoDiffCostFunction<
        ReferencePositionCost, WheelCentrePositionModel::kResidualDim, kSizePos, kSizeQuat,
        kSizeVel, kSizeBg, kSizeSg, kSizeLever, kSizeMount, kSizeRadiusScale, kSizeOriginOffset,
        kSizeTimeOffset>(new ReferencePositionCost(model, nominal));
  }

 private:
  WheelCentrePositionModel model_;
  ModelCostWithInstallation<WheelCentrePositionModel> inner_;
};

}  // namespace factors
}  // namespace wheelins
