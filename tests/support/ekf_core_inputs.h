// Inputs of the EKF core tests (tests/test_ekf_core.cc,
// tests/test_ekf_first_estimate.cc): a MEMS-class noise and a random
// symmetric positive definite covariance over all kStateMax states.
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <random>

#include "wheelins/core/types.h"
#include "wheelins/ekf/error_state_ekf.h"

namespace wheelins {
namespace testsupport {

inline ImuNoise TestNoise() {
  ImuNoise n;
  n.arw = 0.24 * kDegPerSqrtHourToRadPerSqrtSec;
  n.vrw = 3.0 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  n.gb_std = 200.0 * kDegPerHourToRadPerSec;
  n.ab_std = 0.01;
  n.gs_std = 1000.0 * kPpm;
  n.as_std = 1000.0 * kPpm;
  n.corr_time = 1800.0;
  return n;
}

inline ekf::Covariance RandomCovariance(std::mt19937* rng) {
  std::normal_distribution<double> nd;
  Eigen::Matrix<double, ekf::kStateMax, ekf::kStateMax> A;
  for (int i = 0; i < ekf::kStateMax; ++i)
    for (int j = 0; j < ekf::kStateMax; ++j) A(i, j) = 0.1 * nd(*rng);
  return A * A.transpose() + 1e-3 * ekf::Covariance::Identity();
}

}  // namespace testsupport
}  // namespace wheelins
