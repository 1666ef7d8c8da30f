// The wheel-speed/NHC measurement of one update epoch, built once for both
// estimators: the EKF's wheel update (ekf/wheel_ins_filter.cc) and the
// smoother's wheel factor (smoother/, through the EKF front end's update
// records) call this one function, so a change of the measurement or of its
// noise reaches both.
//
// From the raw gyro averaged over the speed window (RunConfig::speed_window
// seconds ending at the update epoch) it returns the configured
// factors::WheelNhcModel (wheel_nhc.h): the row noises of
// RunConfig::wheel_speed_std, the gyro compensation of the speed
// (updates.wheel_speed_gyro_compensation), the Earth rate of the
// mechanization options, and the road-slope noise at the measured speed
// (speed_for_noise = the raw-gyro wheel speed, road_slope_std from the
// estimator's options, ekf.road_slope_std).
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include "wheelins/core/config.h"
#include "wheelins/factors/wheel_nhc.h"

namespace wheelins {
namespace factors {

inline WheelNhcModel WheelMeasurement(const Vec3& gyro_raw_mean_b, const RunConfig& config,
                                      double road_slope_std) {
  WheelNhcModel m;
  m.gyro_raw_b = gyro_raw_mean_b;
  m.omega_ie_n = config.mechanization.omega_ie_n();
  m.sigma_speed = config.wheel_speed_std.x();
  m.sigma_lateral = config.wheel_speed_std.y();
  m.sigma_vertical = config.wheel_speed_std.z();
  m.gyro_compensation = config.wheel_speed_gyro_compensation;
  m.speed_in_wheel_plane = config.wheel_speed_in_wheel_plane;
  m.road_slope_std = road_slope_std;
  m.speed_for_noise = config.installation.WheelSpeed(gyro_raw_mean_b);
  return m;
}

}  // namespace factors
}  // namespace wheelins
