// The calibration tests' wrong installation (tests/test_smoother_calibration.cc,
// tests/test_calibration_gnss.cc): the config's mount angles and lever arm
// zeroed and its radius 3 % too large, the start the calibration must
// recover from. Frames, units: wheelins/core/conventions.h.
#pragma once

#include "wheelins/core/config.h"

namespace wheelins {
namespace test {

constexpr double kWrongRadiusFactor = 1.03;

inline RunConfig WrongInstallation(const RunConfig& run) {
  RunConfig wrong = run;
  wrong.installation.mount_pitch = 0.0;
  wrong.installation.mount_heading = 0.0;
  wrong.installation.lever_arm_b.setZero();
  wrong.installation.wheel_radius *= kWrongRadiusFactor;
  return wrong;
}

}  // namespace test
}  // namespace wheelins
