// Stationary detector for ZUPT / ZIHR.
//
// Over a sliding window of `window` seconds of raw IMU samples it fires when
// all of these hold:
//   rms(|omega^b - r^b|) < gyro_rms_max (the wheel, or the body, does not
//                                          turn; the spin rate of a rolling
//                                          wheel is far above it). r^b is the
//                                          rate the gyro reads at rest
//                                          (SetRestRate: its bias plus the
//                                          Earth rate, from the static
//                                          alignment or the filter's current
//                                          estimate), so that a gyro bias of
//                                          a few deg/s (MEMS) does not hide
//                                          every stop
//   std(f^b) (per axis, the largest) < accel_std_max  (no vibration)
//   |speed|             < speed_max      (Wheel-IMU: the wheel speed from the
//                                          bias-corrected gyro; ODO/INS: the
//                                          odometer)
// and the window is full. The thresholds are at least kRestFactor times the
// statistics of the static alignment period (SetRestStatistics: a vehicle
// idling at rest vibrates, e.g. 0.1-0.4 m/s^2 on a car wheel), so that a
// stop that looks like the start is found whatever the sensor.
// The statistics are running sums over the window (O(1) per sample),
// re-summed periodically to bound rounding; the rms about r^b is
//   (sum |w|^2 dt - 2 r . sum w dt + |r|^2 span) / span.
#pragma once

#include <deque>

#include "wheelins/core/types.h"

namespace wheelins {
namespace estimation {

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
constexpr double kRestFactor = 3.0;

class StationaryDetector {
 public:
  explicit StationaryDetector(const StationaryOptions& options) : options_(options) {}
  void Add(const ImuSample& raw);
  void Clear();
  // The gyro's reading at rest r^b [rad/s] (bias + Earth rate in b).
  void SetRestRate(const Vec3& rest_rate_b) { rest_rate_ = rest_rate_b; }
  // rms |omega - r| [rad/s] and largest per-axis std of f [m/s^2] measured at
  // rest: the thresholds become at least kRestFactor times these.
  void SetRestStatistics(double gyro_rms, double accel_std);
  // True when the window is full and all thresholds hold for `speed` [m/s].
  bool Stationary(double speed) const;
  double GyroRms() const;  // rms |omega - r| over the window
  double AccelStdMax() const;
  double GyroThreshold() const;
  double AccelThreshold() const;

 private:
  StationaryOptions options_;
  std::deque<ImuSample> items_;
  double span_ = 0.0;
  double sum_w2_ = 0.0;  // sum |omega|^2 dt
  Vec3 sum_w_ = Vec3::Zero();   // sum omega dt
  Vec3 rest_rate_ = Vec3::Zero();
  double rest_gyro_rms_ = 0.0;
  double rest_accel_std_ = 0.0;
  Vec3 sum_f_ = Vec3::Zero();   // sum f dt
  Vec3 sum_f2_ = Vec3::Zero();  // sum f.^2 dt
  double last_dt_ = 0.0;
  int adds_since_resum_ = 0;
};

}  // namespace estimation
}  // namespace wheelins
