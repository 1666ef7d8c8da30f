// Stationary detector for ZUPT / ZIHR.
//
// Over a sliding window of `window` seconds of raw IMU samples it fires when
// all of these hold:
//   rms(|omega^b|)      < gyro_rms_max   (the wheel, or the body, does not
//                                          turn; the spin rate of a rolling
//                                          wheel is far above it)
//   std(f^b) (per axis, the largest) < accel_std_max  (no vibration)
//   |speed|             < speed_max      (Wheel-IMU: the wheel speed from the
//                                          gyro; ODO/INS: the odometer)
// and the window is full. The statistics are running sums over the window
// (O(1) per sample), re-summed periodically to bound rounding.
#pragma once

#include <deque>

#include "wheelins/core/types.h"

namespace wheelins {
namespace ekf {

struct StationaryOptions {
  bool enabled = true;
  double window = 0.5;          // [s]
  double gyro_rms_max = 0.01;   // [rad/s]
  // [m/s^2]; <= 0: automatic, kAutoAccelSigmas times the accelerometer's
  // per-sample white noise vrw / sqrt(dt) plus kAutoAccelFloor (a MEMS VRW
  // of 3 m/s/sqrt(h) at 200 Hz is 0.7 m/s^2 per sample; a rolling
  // Wheel-IMU sees gravity turn, a std of several m/s^2).
  double accel_std_max = 0.0;
  double vrw = 0.0;  // [m/s/sqrt(s)], for the automatic threshold
  double speed_max = 0.02;      // [m/s]
};

constexpr double kAutoAccelSigmas = 3.0;
constexpr double kAutoAccelFloor = 0.05;  // [m/s^2]

class StationaryDetector {
 public:
  explicit StationaryDetector(const StationaryOptions& options) : options_(options) {}
  void Add(const ImuSample& raw);
  void Clear();
  // True when the window is full and all thresholds hold for `speed` [m/s].
  bool Stationary(double speed) const;
  double GyroRms() const;
  double AccelStdMax() const;

 private:
  StationaryOptions options_;
  std::deque<ImuSample> items_;
  double span_ = 0.0;
  double sum_w2_ = 0.0;  // sum |omega|^2 dt
  Vec3 sum_f_ = Vec3::Zero();   // sum f dt
  Vec3 sum_f2_ = Vec3::Zero();  // sum f.^2 dt
  double last_dt_ = 0.0;
  int adds_since_resum_ = 0;
};

}  // namespace ekf
}  // namespace wheelins
