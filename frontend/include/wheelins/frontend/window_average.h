// Time-window averaging of IMU samples and update scheduling, both in
// seconds and independent of the IMU rate.
//
// WindowAverage keeps the samples whose interval (t - dt, t] ends within the
// last `window` seconds and returns their time-weighted mean
//     mean = sum_i x_i dt_i / sum_i dt_i,
// the mean rate over the covered span (each sample is a rate averaged over
// its interval, conventions.h "IMU samples"). It is "full" once the samples
// cover at least window - half a sample interval. The original Wheel-INS
// averages the last 20 gyro samples at 200 Hz (0.1 s) the same way.
//
// UpdateScheduler fires when at least `interval` seconds have passed since
// the last update (the original: ODO_dt = 0.5 s), measured on the data's
// clock; the first update is due `interval` after the start. With an
// anchor (updates.clock_anchor; the several-IMU runs set it for every IMU,
// vehicle_batch.h) the updates are due on the ticks anchor + k interval
// instead: each IMU updates at its first sample at or after a tick, so
// the update epochs of IMUs on different clocks are at most one sample
// apart.
#pragma once

#include <cmath>
#include <deque>

#include "wheelins/core/types.h"

namespace wheelins {
namespace frontend {

class WindowAverage {
 public:
  explicit WindowAverage(double window) : window_(window) {}

  // Adds a sample x with its interval dt ending at t; drops the samples
  // that left the window.
  void Add(double t, double dt, const Vec3& x);
  void Clear();
  bool Full() const;
  Vec3 Mean() const;
  double Span() const { return span_; }
  std::size_t size() const { return items_.size(); }
  double window() const { return window_; }

 private:
  struct Item {
    double t;
    double dt;
    Vec3 x;
  };
  double window_;
  std::deque<Item> items_;
  Vec3 sum_ = Vec3::Zero();  // sum x dt
  double span_ = 0.0;         // sum dt
  double last_dt_ = 0.0;
  int adds_since_resum_ = 0;
};

class UpdateScheduler {
 public:
  // anchor: NaN for none.
  explicit UpdateScheduler(double interval, double anchor = std::nan(""))
      : interval_(interval), anchor_(anchor) {}
  void Start(double t) { last_ = t; }
  bool Due(double t) const {
    if (!std::isnan(anchor_) && interval_ > 0.0) {
      // The first tick after the last update: anchor + k interval > last_.
      const double k = std::floor((last_ - anchor_) / interval_ + kTimeTolerance) + 1.0;
      return t >= anchor_ + k * interval_ - kTimeTolerance;
    }
    return t - last_ >= interval_ - kTimeTolerance;
  }
  void Mark(double t) { last_ = t; }
  double interval() const { return interval_; }

 private:
  // Timestamps are float64 seconds of week: a 1 us tolerance absorbs their
  // rounding without moving an update by a whole sample.
  static constexpr double kTimeTolerance = 1e-6;
  double interval_;
  double anchor_;
  double last_ = 0.0;
};

}  // namespace frontend
}  // namespace wheelins
