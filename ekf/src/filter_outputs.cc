// The EKF's current epoch for the run's outputs (estimation/outputs.h).
#include <algorithm>
#include <cmath>

#include "wheelins/ekf/wheel_ins_filter.h"

namespace wheelins {
namespace ekf {

estimation::OutputEpoch FilterEpoch(const WheelInsFilter& filter) {
  const ErrorStateEkf& ekf = filter.ekf();
  estimation::OutputEpoch epoch;
  epoch.nav = ekf.nav();
  epoch.errors = ekf.errors();
  const Covariance& P = ekf.P();
  for (int k = 0; k < factors::kFull; ++k) epoch.std[k] = std::sqrt(std::max(0.0, P(k, k)));
  epoch.vehicle = filter.Vehicle();
  return epoch;
}

}  // namespace ekf
}  // namespace wheelins
