// Shared pieces of the Monte-Carlo NEES tests (tests/test_ekf_nees.cc,
// tests/test_smoother_window_nees.cc): the vehicle heading of an attitude
// with its Jacobian, and a run config whose initial errors are drawn from
// the prior the estimator is given. Definitions in test_ekf_nees.cc's header.
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "wheelins/core/config.h"
#include "wheelins/core/rotation.h"

namespace wheelins {
namespace testsupport {

// Heading of the level vehicle frame (the axle's horizontal projection
// minus AxleYaw) and its Jacobian J with respect to the n-frame attitude
// error phi (a_true = Exp(phi) a_hat).
inline double AxleHeading(const Mat3& C_n_b, const RunConfig& c, Eigen::RowVector3d* J) {
  const Vec3 a_n = C_n_b * c.installation.C_w_b().transpose() * Vec3::UnitX();
  const double h2 = a_n.x() * a_n.x() + a_n.y() * a_n.y();
  const Eigen::RowVector3d dpsi_da(-a_n.y() / h2, a_n.x() / h2, 0.0);
  *J = -dpsi_da * Skew(a_n);
  return std::atan2(a_n.y(), a_n.x()) - AxleYaw(c.installation.axle);
}

// The run config with its initial position and attitude errors drawn from
// N(0, diag(initial.position_std^2)) and N(0, diag(tilt^2, tilt^2, yaw^2)).
inline RunConfig WithInitialErrors(const RunConfig& exact, std::mt19937* rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  RunConfig c = exact;
  const Vec3 sp = exact.initial.position_std;
  c.initial.position_n += Vec3(sp.x() * n01(*rng), sp.y() * n01(*rng), sp.z() * n01(*rng));
  const Vec3& sa = exact.initial.attitude_std;  // roll, pitch, yaw
  const double tilt = std::max(sa.x(), sa.y());
  const Vec3 phi0(tilt * n01(*rng), tilt * n01(*rng), sa.z() * n01(*rng));
  const Mat3 C_n_b = ExpSO3<double>(phi0) * EulerToMatrix<double>(*exact.initial.attitude_rpy);
  c.initial.attitude_rpy = MatrixToEuler<double>(C_n_b);
  return c;
}

}  // namespace testsupport
}  // namespace wheelins
