// Gauss-Markov IMU-error factor; the model is in imu_error_factor.h.
#include "wheelins/smoother/imu_error_factor.h"

#include <Eigen/Core>
#include <cmath>
#include <sstream>

#include "wheelins/core/error.h"

namespace wheelins {
namespace smoother {

double GaussMarkovStd(const ImuNoise& noise, ImuErrorKind kind) {
  switch (kind) {
    case ImuErrorKind::kGyroBias: return noise.gb_std;
    case ImuErrorKind::kAccelBias: return noise.ab_std;
    case ImuErrorKind::kGyroScale: return noise.gs_std;
    case ImuErrorKind::kAccelScale: return noise.as_std;
  }
  return 0.0;
}

ImuErrorFactor::ImuErrorFactor(double dt, double corr_time, double sigma)
    : decay_(std::exp(-dt / corr_time)),
      sigma_d_(sigma * std::sqrt(-std::expm1(-2.0 * dt / corr_time))) {}

ceres::CostFunction* ImuErrorFactor::Create(double t_i, double t_j, double corr_time,
                                            double sigma) {
  const double dt = t_j - t_i;
  auto fail = [&](const std::string& what) {
    std::ostringstream where;
    where.precision(12);
    where << "IMU-error factor t = " << t_i << " .. " << t_j << " s";
    throw InputError("", where.str(), what);
  };
  if (!std::isfinite(dt) || !(dt > 0.0)) fail("the node interval must be > 0");
  if (!std::isfinite(corr_time) || !(corr_time > 0.0)) {
    fail("the Gauss-Markov correlation time must be finite and > 0");
  }
  if (!std::isfinite(sigma) || !(sigma > 0.0)) {
    fail("the Gauss-Markov std must be finite and > 0 (hold the block constant instead)");
  }
  auto* factor = new ImuErrorFactor(dt, corr_time, sigma);
  if (!(factor->sigma_d() > 0.0)) {
    delete factor;
    fail("the driving-noise std underflows to 0 (dt much smaller than the correlation time)");
  }
  return factor;
}

bool ImuErrorFactor::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  Eigen::Map<const Eigen::Vector3d> x_i(parameters[0]);
  Eigen::Map<const Eigen::Vector3d> x_j(parameters[1]);
  Eigen::Map<Eigen::Vector3d> r(residuals);
  const double inv_sigma = 1.0 / sigma_d_;
  r = (x_j - decay_ * x_i) * inv_sigma;
  if (jacobians != nullptr) {
    using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    if (jacobians[0] != nullptr) {
      Eigen::Map<RowMat3> d_res_d_xi(jacobians[0]);
      d_res_d_xi = RowMat3::Identity() * (-decay_ * inv_sigma);
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<RowMat3> d_res_d_xj(jacobians[1]);
      d_res_d_xj = RowMat3::Identity() * inv_sigma;
    }
  }
  return r.allFinite();
}

}  // namespace smoother
}  // namespace wheelins
