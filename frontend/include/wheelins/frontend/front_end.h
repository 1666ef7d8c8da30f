// The Wheel-INS front end, below every estimator: the update clock, the gyro
// windows, the stationary detector and the measurement builders. It is fed
// each IMU sample after the estimator's prediction and returns the
// measurements of the epochs that fall due (an UpdateEpoch); the estimator
// applies them (the EKF, ekf/wheel_ins_filter.h) or adds them as factors
// (the smoothers, through their navigator, navigator.h).
//
// Built-in measurements, at an update epoch (every RunConfig::update_interval
// seconds of data time, UpdateScheduler):
//   stationary (FrontEndOptions::zupt or zihr, and the detector fires):
//     ZUPT (factors::ZuptModel) and ZIHR (factors::ZihrRateModel on the raw
//     gyro averaged over the update interval; consecutive windows are
//     disjoint, so repeated updates do not double-count);
//   else Wheel-IMU: wheel-speed/NHC (factors::WheelMeasurement of the raw
//     gyro averaged over RunConfig::speed_window seconds, once the window is
//     full; until then the epoch waits);
//   else ODO/INS: odometer/NHC (the odometer speed linearly interpolated at
//     the epoch; outside the record none).
// Registered measurements (registry.h): each source is polled at every
// sample that is not after a gap.
//
// State-dependent decisions are explicit queries to "the estimate"
// (Estimate, the estimator that runs the front end): each estimator answers
// them from its own state.
//   RestRate(e)       what the gyro reads at rest, b_g + C_b_n omega_ie^n:
//                     the stationary detector's rates are taken about it
//                     (estimation/stationary_detector.h);
//   Speed(e)          the wheel speed of the speed window corrected by the
//                     estimate's IMU errors (the detector's speed; the
//                     EKF's divergence monitor compares it with the
//                     predicted speed);
//   SpeedLagShift(e)  the averaged gyro gives the mean speed over the
//                     window, about the speed of window/2 earlier; the
//                     speed row is compared with the mean of the predicted
//                     forward wheel-centre velocity over the same window:
//                       shift = e_x^T C_v_n (v_wheel^n(t) - mean_window(v_wheel^n)),
//                     v_wheel^n = v^n + C_n_b (omega_nb^b x l^b) (Estimate::
//                     VehicleVelocity, not the IMU velocity, whose lever-arm
//                     part turns with the wheel within the window), C_v_n
//                     the models' level vehicle frame; the NHC rows hold at
//                     every instant and are not shifted
//                     (FrontEndOptions::speed_lag_compensation; docs/ekf.md
//                     "Updates");
//   the gate          is the applying estimator's own (the EKF's chi-square
//                     test; a smoother on the EKF's decisions takes its
//                     verdicts, AppliedMeasurement::accepted).
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <memory>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/estimation/initialization.h"
#include "wheelins/estimation/stationary_detector.h"
#include "wheelins/frontend/measurement.h"
#include "wheelins/frontend/registry.h"
#include "wheelins/frontend/window_average.h"

namespace wheelins {
namespace frontend {

// The decisions' keys (read with the `ekf` section: ekf/ekf_options.h names
// them; docs/config.md).
struct FrontEndOptions {
  estimation::Mode mode = estimation::Mode::kWheelImu;
  estimation::StationaryOptions stationary;  // vrw: taken from the run's imu_noise
  bool zupt = true;
  double zupt_std = 0.01;       // [m/s] per axis
  bool zihr = true;
  double zihr_rate_std = 0.0;   // [rad/s] added to the gyro-noise std
  double road_slope_std = 3.0 * kDegToRad;  // [rad] (factors::WheelNhcModel)
  bool speed_lag_compensation = true;
};

// What the front end asks the estimator that runs it (header).
class Estimate {
 public:
  virtual ~Estimate() = default;
  virtual const NavState& nav() const = 0;
  virtual const ImuErrors& errors() const = 0;
  // The velocity of the vehicle point in n: the wheel centre (Wheel-IMU)
  // or the odometer point (ODO/INS), v^n + C_n_b (omega_nb^b x l^b).
  virtual Vec3 VehicleVelocity() const = 0;
};

// The measurements of one sample.
struct UpdateEpoch {
  double t = 0.0;
  bool stationary = false;  // the detector fired (ZUPT / ZIHR)
  double speed = 0.0;       // [m/s] Speed(e) at the epoch
  // Wheel-IMU, not stationary: the wheel-speed/NHC measurement is made (a
  // full speed window); false with `wheel_degenerate` when the speed-lag
  // shift has no level vehicle frame (a vertical axle).
  bool wheel = false;
  bool wheel_degenerate = false;
  // In the order to apply: the built-in kinds, then the registered ones.
  std::vector<std::shared_ptr<const Measurement>> measurements;
};

class FrontEnd {
 public:
  FrontEnd(const RunConfig& run, const FrontEndOptions& options);

  // ODO/INS mode: the odometer record.
  void SetOdometer(const OdoSeries& odo);
  void AddSource(std::shared_ptr<MeasurementSource> source);

  // The clock starts at the initialisation epoch.
  void Start(double t) { scheduler_.Start(t); }
  // An update was made (or the state re-initialised) at t: the next is due
  // update_interval later.
  void MarkClock(double t) { scheduler_.Mark(t); }
  // Forgets the windows and the detector's history (a gap, a
  // re-initialisation).
  void ClearWindows();
  // The rest statistics of the static alignment (stationary_detector.h).
  void SetRestStatistics(double gyro_rms, double accel_std) {
    detector_.SetRestStatistics(gyro_rms, accel_std);
  }

  // One raw sample (not after a gap) after the estimate's prediction of it;
  // `v_prev` the estimate's VehicleVelocity before the prediction. Returns
  // the sample's measurements (none: nothing due).
  UpdateEpoch Add(const ImuSample& raw, const Vec3& v_prev, const Estimate& estimate);

  // The queries of the header.
  Vec3 RestRate(const Estimate& estimate) const;
  double Speed(const Estimate& estimate) const;
  bool SpeedLagShift(const Estimate& estimate, Vec3* shift) const;

  const FrontEndOptions& options() const { return options_; }

 private:
  bool OdometerSpeed(double t, double* speed) const;
  void Stationary(double t, UpdateEpoch* epoch);
  void Moving(double t, const Estimate& estimate, UpdateEpoch* epoch);

  RunConfig run_;
  FrontEndOptions options_;
  WindowAverage speed_window_;     // raw gyro over the speed window
  WindowAverage velocity_window_;  // the estimate's wheel-centre velocity over the same window
  WindowAverage rate_window_;      // raw gyro over the update interval (ZIHR)
  estimation::StationaryDetector detector_;
  UpdateScheduler scheduler_;
  OdoSeries odo_;
  mutable std::size_t odo_cursor_ = 0;
  std::vector<std::shared_ptr<MeasurementSource>> sources_;
};

}  // namespace frontend
}  // namespace wheelins
