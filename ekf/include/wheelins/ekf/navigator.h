// The EKF as a navigator (frontend/navigator.h): what the smoothers run on
// when they take the EKF's decisions (its stationary detector, speed-lag
// shift and gate; docs/smoother.md). A WheelInsFilter with an epoch after
// every sample (output_interval 0) and without the gyro axle-coupling
// states, which the smoothers' IMU factors do not model (docs/config.md).
//
//   BatchSmoother smoother(run, ekf_options, smoother_options);
// finds MakeNavigator by argument-dependent lookup (NavigatorFactory).
#pragma once

#include <memory>

#include "wheelins/core/config.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/frontend/navigator.h"

namespace wheelins {
namespace ekf {

std::unique_ptr<frontend::Navigator> MakeNavigator(const EkfOptions& options,
                                                   const RunConfig& run);

}  // namespace ekf
}  // namespace wheelins
