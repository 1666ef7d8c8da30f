// The IMU factor; the residual is in imu_factor.h.
#include "wheelins/smoother/imu_factor.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <sstream>

#include "wheelins/core/error.h"

namespace wheelins {
namespace smoother {

namespace {

std::string IntervalWhere(const Preintegration& p) {
  std::ostringstream s;
  s.precision(12);
  s << "IMU factor t = " << p.t_start() << " .. " << p.t_end() << " s";
  return s.str();
}

// Node i's errors from the blocks; the gyro non-orthogonality is not a block
// (preintegration.h): the linearisation point's, held.
ImuErrors ErrorsFromBlocks(double const* const* parameters, const Preintegration& p) {
  ImuErrors e;
  e.ng = p.lin().ng;
  e.bg = Eigen::Map<const Vec3>(parameters[kImuBlockBg]);
  e.ba = Eigen::Map<const Vec3>(parameters[kImuBlockBa]);
  e.sg = Eigen::Map<const Vec3>(parameters[kImuBlockSg]);
  e.sa = Eigen::Map<const Vec3>(parameters[kImuBlockSa]);
  return e;
}

// The templated residual of imu_factor.h, reading the Preintegration's
// current deltas (double) and whitening with `sqrt_information` (nullptr:
// unwhitened).
struct ImuResidual {
  const Preintegration* preint;
  const PreintCovariance* sqrt_information;

  template <typename T>
  bool operator()(const T* p_i, const T* q_i, const T* v_i, const T* bg, const T* ba,
                  const T* sg, const T* sa, const T* p_j, const T* q_j, const T* v_j,
                  T* residual) const {
    using V3 = Vec3T<T>;
    using M3 = Mat3T<T>;
    const Preintegration& P = *preint;
    const Eigen::Map<const V3> pi(p_i), vi(v_i), pj(p_j), vj(v_j);
    const M3 R_i = Eigen::Map<const Eigen::Quaternion<T>>(q_i).toRotationMatrix();
    const M3 R_j = Eigen::Map<const Eigen::Quaternion<T>>(q_j).toRotationMatrix();
    Eigen::Matrix<T, kErrDim, 1> de;
    const ImuErrors& lin = P.lin();
    de.template segment<3>(kErrBg) = Eigen::Map<const V3>(bg) - lin.bg.cast<T>();
    de.template segment<3>(kErrBa) = Eigen::Map<const V3>(ba) - lin.ba.cast<T>();
    de.template segment<3>(kErrSg) = Eigen::Map<const V3>(sg) - lin.sg.cast<T>();
    de.template segment<3>(kErrSa) = Eigen::Map<const V3>(sa) - lin.sa.cast<T>();
    const PreintJacobian& J = P.jacobian();
    const V3 dp = P.delta_p().cast<T>() + J.middleRows<3>(kPreintPos).cast<T>() * de;
    const V3 dv = P.delta_v().cast<T>() + J.middleRows<3>(kPreintVel).cast<T>() * de;
    const V3 dphi = J.middleRows<3>(kPreintAtt).cast<T>() * de;
    const M3 dR = P.delta_R().cast<T>() * ExpSO3<T>(dphi);

    const double Dt = P.dt();
    const Vec3 g_n = P.params().mechanization.g_n();
    const Vec3 w = P.params().mechanization.omega_ie_n();
    const V3 wT = w.cast<T>();
    const V3 earth_p = wT.cross(V3(R_i * P.earth_Yp().cast<T>() + vi * T(Dt * Dt) +
                                   (2.0 * P.earth_S1() * g_n).cast<T>()));
    const V3 earth_v = wT.cross(V3(R_i * P.earth_Yv().cast<T>() + vi * T(2.0 * Dt) +
                                   (2.0 * P.earth_s1() * g_n).cast<T>()));
    Eigen::Matrix<T, kPreintDim, 1> r;
    r.template segment<3>(kPreintPos) =
        R_i.transpose() * V3(pj - pi - vi * T(Dt) - (0.5 * Dt * Dt * g_n).cast<T>() + earth_p) - dp;
    r.template segment<3>(kPreintVel) =
        R_i.transpose() * V3(vj - vi - (Dt * g_n).cast<T>() + earth_v) - dv;
    const M3 E = ExpSO3<double>(Vec3(-w * Dt)).cast<T>();
    const M3 R_err = dR.transpose() * R_i.transpose() * E.transpose() * R_j;
    T aa[3];
    ceres::RotationMatrixToAngleAxis(R_err.data(), aa);  // column-major (Eigen default)
    r.template segment<3>(kPreintAtt) = Eigen::Map<const V3>(aa);

    Eigen::Map<Eigen::Matrix<T, kPreintDim, 1>> out(residual);
    if (sqrt_information != nullptr) {
      out = sqrt_information->cast<T>() * r;
    } else {
      out = r;
    }
    return true;
  }
};

using ImuAutoDiff = ceres::AutoDiffCostFunction<ImuResidual, kPreintDim, 3, 4, 3, 3, 3, 3, 3, 3, 4, 3>;

}  // namespace

ImuFactor::ImuFactor(std::shared_ptr<Preintegration> preintegration)
    : preint_(std::move(preintegration)),
      autodiff_(new ImuAutoDiff(new ImuResidual{preint_.get(), &sqrt_information_})) {
  UpdateSqrtInformation();
}

ImuFactor::~ImuFactor() = default;

ceres::CostFunction* ImuFactor::Create(std::shared_ptr<Preintegration> preintegration) {
  if (preintegration == nullptr) throw InputError("", "IMU factor", "no preintegration");
  if (preintegration->num_samples() == 0 || !(preintegration->dt() > 0.0)) {
    throw InputError("", IntervalWhere(*preintegration),
                     "degenerate interval: no IMU samples between the nodes");
  }
  return new ImuFactor(std::move(preintegration));
}

void ImuFactor::UpdateSqrtInformation() const {
  const PreintCovariance& cov = preint_->covariance();
  Eigen::LLT<PreintCovariance> llt(cov);
  if (llt.info() != Eigen::Success || !cov.allFinite()) {
    throw InputError("", IntervalWhere(*preint_),
                     "the preintegrated covariance is not positive definite (zero IMU white "
                     "noise arw or vrw?)");
  }
  sqrt_information_ = llt.matrixL().solve(PreintCovariance::Identity());
}

void ImuFactor::MaybeReintegrate(double const* const* parameters) const {
  const ImuErrors current = ErrorsFromBlocks(parameters, *preint_);
  if (!current.bg.allFinite() || !current.ba.allFinite() || !current.sg.allFinite() ||
      !current.sa.allFinite()) {
    return;  // Evaluate reports the non-finite residual
  }
  if (preint_->NeedsReintegration(current)) {
    preint_->Reintegrate(current);
    UpdateSqrtInformation();
    ++num_reintegrations_;
  }
}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  std::lock_guard<std::mutex> lock(mutex_);
  MaybeReintegrate(parameters);
  const bool ok = autodiff_->Evaluate(parameters, residuals, jacobians);
  bool finite = ok;
  for (int i = 0; finite && i < kPreintDim; ++i) finite = std::isfinite(residuals[i]);
  if (!finite) {
    LOG_FIRST_N(WARNING, 20) << IntervalWhere(*preint_)
                             << ": non-finite residual (NaN or Inf in a node's parameter blocks)";
    return false;
  }
  return true;
}

bool ImuFactor::UnwhitenedResidual(double const* const* parameters, double* residual9) const {
  std::lock_guard<std::mutex> lock(mutex_);
  MaybeReintegrate(parameters);
  const ImuResidual functor{preint_.get(), nullptr};
  return functor(parameters[0], parameters[1], parameters[2], parameters[3], parameters[4],
                 parameters[5], parameters[6], parameters[7], parameters[8], parameters[9],
                 residual9);
}

}  // namespace smoother
}  // namespace wheelins
