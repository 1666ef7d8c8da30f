// The smoother's factors on one node that are not measurement models of
// factors/: the prior of the first node, and the shifted measurement that
// carries the EKF front end's speed-lag correction into a model's residual.
//
// Parameter blocks follow factors/cost.h: p_n[3], q_n_b[4] (Eigen x, y, z,
// w, ceres::EigenQuaternionManifold, tangent = phi / 2), v_n[3], then the
// IMU errors bg[3], ba[3], sg[3], sa[3].
// Frames, signs, units: wheelins/core/conventions.h; error state and its
// perturbation: wheelins/factors/error_state.h.
#pragma once

#include <array>
#include <vector>

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "wheelins/core/types.h"
#include "wheelins/factors/error_state.h"
#include "wheelins/factors/model_state.h"

namespace wheelins {
namespace smoother {

// phi with Exp(phi) C_ref = C(q) (the EKF's attitude error, error_state.h),
// from the quaternions: phi = Log(q q_ref^-1).
template <typename T>
Vec3T<T> AttitudeError(const Eigen::Quaternion<T>& q, const Quat& q_ref) {
  using std::atan2;
  using std::sqrt;
  Eigen::Quaternion<T> dq = q * q_ref.conjugate().cast<T>();
  if (dq.w() < T(0)) dq.coeffs() = -dq.coeffs();
  const Vec3T<T> u = dq.vec();
  const T s2 = u.squaredNorm();
  constexpr double kSmall = 1e-20;  // |u|^2 below: first order (exact derivative at 0)
  if (s2 < T(kSmall)) return T(2) * u / dq.w();
  const T s = sqrt(s2);
  return T(2) * atan2(s, dq.w()) * u / s;
}

// Gaussian prior on the first node from the EKF's initialisation (static
// alignment, estimation/initialization.h) with the EKF's initial covariance P0:
//   r = S [dr, dv, phi, d_bg, d_ba, d_sg, d_sa]  (error-state order, 21 rows)
// with dx = x - x_0 (phi as AttitudeError), S^T S = P0^-1 on the states of
// the layout and zero rows for the others (their blocks are constant).
class NodePrior {
 public:
  static constexpr int kResidualDim = factors::kFull;
  using SqrtInfo = Eigen::Matrix<double, factors::kFull, factors::kFull>;

  NodePrior(const NavState& nav0, const ImuErrors& errors0, const SqrtInfo& S)
      : nav0_(nav0), errors0_(errors0), S_(S) {}

  template <typename T>
  bool operator()(const T* p_n, const T* q_n_b, const T* v_n, const T* bg, const T* ba,
                  const T* sg, const T* sa, T* residual) const {
    using M3 = Eigen::Map<const Vec3T<T>>;
    Eigen::Matrix<T, factors::kFull, 1> dx;
    dx.template segment<3>(factors::kPos) = M3(p_n) - nav0_.p_n.cast<T>();
    dx.template segment<3>(factors::kVel) = M3(v_n) - nav0_.v_n.cast<T>();
    dx.template segment<3>(factors::kAtt) =
        AttitudeError<T>(Eigen::Quaternion<T>(Eigen::Map<const Eigen::Quaternion<T>>(q_n_b)),
                         nav0_.q_n_b);
    dx.template segment<3>(factors::kBg) = M3(bg) - errors0_.bg.cast<T>();
    dx.template segment<3>(factors::kBa) = M3(ba) - errors0_.ba.cast<T>();
    dx.template segment<3>(factors::kSg) = M3(sg) - errors0_.sg.cast<T>();
    dx.template segment<3>(factors::kSa) = M3(sa) - errors0_.sa.cast<T>();
    Eigen::Map<Eigen::Matrix<T, factors::kFull, 1>> r(residual);
    r = S_.cast<T>() * dx;
    return true;
  }

  // S from P0: the Cholesky factor of the inverse of P0's leading dim x dim
  // block (the layout's states), zero elsewhere. Returns false when that
  // block is not positive definite.
  static bool SqrtInformationFromCovariance(
      const Eigen::Matrix<double, factors::kFull, factors::kFull>& P0, int dim, SqrtInfo* S) {
    S->setZero();
    const Eigen::MatrixXd P = P0.topLeftCorner(dim, dim);
    Eigen::LLT<Eigen::MatrixXd> llt(P);
    if (llt.info() != Eigen::Success) return false;
    // P = L L^T -> P^-1 = L^-T L^-1, S = L^-1.
    const Eigen::MatrixXd Linv =
        llt.matrixL().solve(Eigen::MatrixXd::Identity(dim, dim));
    if (!Linv.allFinite()) return false;
    S->topLeftCorner(dim, dim) = Linv;
    return true;
  }

  // As SqrtInformationFromCovariance, for the marginal of P0 over the
  // states k < dim with keep[k]: S^T S = the inverse of that marginal on
  // them, zero rows and columns for the others (free: the prior says
  // nothing of them). Returns false when the marginal is not positive
  // definite.
  static bool SqrtInformationOfMarginal(
      const Eigen::Matrix<double, factors::kFull, factors::kFull>& P0, int dim,
      const std::array<bool, factors::kFull>& keep, SqrtInfo* S) {
    S->setZero();
    std::vector<int> kept;
    for (int k = 0; k < dim; ++k) {
      if (keep[k]) kept.push_back(k);
    }
    const int n = static_cast<int>(kept.size());
    if (n == 0) return true;
    Eigen::MatrixXd P(n, n);
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) P(r, c) = P0(kept[r], kept[c]);
    }
    Eigen::LLT<Eigen::MatrixXd> llt(P);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::MatrixXd Linv = llt.matrixL().solve(Eigen::MatrixXd::Identity(n, n));
    if (!Linv.allFinite()) return false;
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) (*S)(r, kept[c]) = Linv(r, c);
    }
    return true;
  }

  static ceres::CostFunction* Create(const NavState& nav0, const ImuErrors& errors0,
                                     const SqrtInfo& S) {
    return new ceres::AutoDiffCostFunction<NodePrior, kResidualDim, 3, 4, 3, 3, 3, 3, 3>(
        new NodePrior(nav0, errors0, S));
  }

 private:
  NavState nav0_;
  ImuErrors errors0_;
  SqrtInfo S_;
};

}  // namespace smoother
}  // namespace wheelins
