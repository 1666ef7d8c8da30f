// The Wheel-INS EKF as a whole: initialisation, IMU propagation, wheel-speed
// (or odometer) + NHC updates at a fixed interval, ZUPT/ZIHR when stationary,
// gaps, innovation gating, and the per-epoch outputs. docs/ekf.md gives the
// full description.
//
// Frames, signs, units: wheelins/core/conventions.h. Error state and
// perturbation: wheelins/factors/error_state.h. The measurements, their
// epochs and the decisions behind them come from the front end
// (frontend/front_end.h: the update clock, the gyro windows, the
// stationary detector, the wheel-speed/NHC, odometer/NHC, ZUPT and ZIHR
// builders, the speed-lag shift, and the sources of registered kinds,
// frontend/registry.h); the filter is its Estimate (it answers the rest
// rate, the speed and the speed-lag queries from its own state) and applies
// each measurement (frontend::Measurement::Linearize: every H comes from the
// measurement-model layer, none is hand-coded here) with its kind's gate and
// inflation policy. docs/ekf.md "Updates" gives the models and the
// speed-lag compensation.
// Gaps (an interval longer than ImuSource::max_gap), Wheel-IMU mode with
// EkfOptions::gap_reacquisition (default): the wheel's rotation angle is lost
// across the gap (docs/ekf.md "Updates", "Gaps while driving"), so the sample after it is NOT
// predicted through. The next ReacquisitionOptions::window seconds are
// buffered and the state at the first sample after the gap is re-initialised
// (wheel_reacquisition.h): attitude about the axle and axle tilt from gravity
// in the wheel plane, the axle heading advanced by the mean of the yaw rates
// before (the axle heading's rate, smoothed over 0.2 s) and after the gap,
// speed from the wheel gyro (straight-line fit over the window), position by
// the mean of the wheel-centre velocities before and after it; P's
// navigation blocks are opened (unknown vehicle acceleration 1 m/s^2 and
// yaw-rate change 0.05 rad/s over the gap, speed 0.1 m/s + 2 %, tilt 2 deg,
// uncorrelated with the IMU errors, which are kept), the coning memory and
// the windows are cleared, and the buffered samples are then processed
// normally. A warning gives the gap and the correction. ODO/INS mode, or
// gap_reacquisition false: the previous prediction across the gap with
// P_vv += (g gap)^2, P_pp += (g gap^2 / 2)^2 and the first update ungated.
// Consistency inflation (EkfOptions::inflation_after_rejections): when
// that many updates of one kind in a row fail the gate, the innovations are
// not outliers but a P that is too small for the data: a tuning that
// under-states a sensor error (the original program's gs_std of 50 ppm on
// a MEMS gyro whose axle scale factor is 1600 ppm lets the wheel angle drift
// by s omega_spin, 1 deg/s at 12 rad/s, which no state can absorb within
// its prior). P is multiplied by the factor lambda >= 1 for which the
// update's NIS equals its dof (r^T (lambda H P H^T + R)^-1 r = m, at most
// EkfOptions::max_inflation; the fading-memory filter's adaptive factor),
// and the update is applied: the filter re-opens instead of locking itself
// out. Counted in UpdateCounts::inflated and logged. A single outlier is
// still rejected. Only wheel-speed/NHC (odometer/NHC) updates inflate: ZUPT
// and ZIHR are conditional on a stationarity decision, and a streak of
// their gate failures says that decision is wrong (a steered wheel turned
// at a standstill, a creeping car), not that P is too small (evidence:
// docs/ekf.md "Updates", consistency inflation). They stay rejected (and forced only after
// max_consecutive_rejections, as every kind).
// Divergence (divergence_monitor.h: non-finite state, |v| > max_speed,
// predicted speed off the wheel gyro's by speed_error, a streak of rejected
// wheel updates): logged as an ERROR with its time, listed in
// FilterStats::divergences, and recovered the same way, from the last wheel
// update the gate accepted (position dead-reckoned from it with the wheel
// gyro's distance, its axle heading), the IMU-error states reset to their
// initial values and covariance; wheelins_run then exits with status 3.
//
// Sequence per IMU sample k (raw, after_gap):
//   raw' = raw + raw_gyro_offset
//   ekf.Predict(raw', after_gap)
//   if not after_gap: epoch = front_end.Add(raw', v_prev, *this)
//       (a wheel-speed/NHC measurement under the divergence monitor, then
//       the others in order: ZUPT, ZIHR or odometer/NHC, registered kinds)
//   output epoch (every output_interval seconds)
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/run_events.h"
#include "wheelins/ekf/divergence_monitor.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/ekf/error_state_ekf.h"
#include "wheelins/estimation/initialization.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/frontend/front_end.h"
#include "wheelins/frontend/navigator.h"
#include "wheelins/frontend/measurement.h"

namespace wheelins {
namespace ekf {

// Counters of one kind of update.
struct UpdateCounts {
  std::int64_t attempted = 0;  // due and linearised
  std::int64_t accepted = 0;
  std::int64_t rejected = 0;   // by the chi-square gate (or S not PD)
  std::int64_t degenerate = 0; // the model reported a degenerate geometry
  double nis_sum = 0.0;        // over the accepted ones
  std::int64_t forced = 0;     // accepted without the gate after a rejection streak
  std::int64_t inflated = 0;   // accepted after a consistency inflation of P
  double max_inflation = 1.0;  // largest factor applied to P
  int consecutive_rejections = 0;
};

// The navigator's counts (frontend/navigator.h: samples, gaps, time span,
// distance, alignment, and every gap, divergence and re-acquisition with its
// time, in time order, wheelins/core/run_events.h: gap at the first sample
// after it, detail "IMU gap of <dt> s (<t - dt> .. <t> s)"; divergence at
// the sample that showed it, detail the reason and value; re-acquisition at
// the epoch it re-initialised, detail what it followed and the speed found)
// and the EKF's own.
struct FilterStats : frontend::NavigationStats {
  UpdateCounts wheel;               // wheel speed (or odometer) + NHC
  UpdateCounts zupt;
  UpdateCounts zihr;
  // Measurements of registered kinds (frontend/registry.h), by kind in the
  // order their sources were added.
  std::vector<std::pair<const frontend::MeasurementKind*, UpdateCounts>> extension;
  std::int64_t stationary_epochs = 0;  // update epochs found stationary
  std::vector<DivergenceEvent> divergences;  // detected by the monitor (each recovered)
  bool Diverged() const { return !divergences.empty(); }
};

// The filter is the front end's estimate (frontend/front_end.h): it
// answers the front end's queries from its own state.
class WheelInsFilter : public frontend::Estimate {
 public:
  // Epoch callback: the filter after the epoch's prediction and update.
  using EpochCallback = std::function<void(const WheelInsFilter&)>;

  WheelInsFilter(const RunConfig& config, const EkfOptions& options);
  ~WheelInsFilter();

  // The odometer record (ODO/INS mode). Throws InputError when it is empty.
  void SetOdometer(const OdoSeries& odo);
  void SetEpochCallback(EpochCallback cb) { callback_ = std::move(cb); }
  // Called at every measurement applied (degenerate ones are not), before
  // its epoch callback, with the gate's verdict (frontend/measurement.h).
  using MeasurementCallback = std::function<void(const frontend::AppliedMeasurement&)>;
  void SetMeasurementCallback(MeasurementCallback cb) { measurement_callback_ = std::move(cb); }
  // A source of a registered measurement kind (frontend/registry.h): its
  // measurements are applied at the samples that reach their times, gated
  // and inflated by their kind's policy, counted in FilterStats::extension.
  void AddSource(std::shared_ptr<frontend::MeasurementSource> source);

  // Feeds one raw IMU sample (in time order). The first samples are
  // buffered until the static period is covered (or, with a configured
  // attitude and no static period, the first sample initialises at once).
  void AddImu(const ImuSample& raw, bool after_gap = false);
  // Ends the run. Throws InputError if the data ended before the filter
  // could be initialised.
  void Finish();

  bool initialized() const { return initialized_; }
  // Buffering the window of a re-acquisition (after a gap or a divergence):
  // no epochs until it is done (stats().reacquisitions counts them).
  bool reacquiring() const { return reacq_.active; }
  const ErrorStateEkf& ekf() const { return *ekf_; }
  // The core, for the stacked several-IMU filter (vehicle_ekf.h: its
  // covariance link, corrections and covariance from the joint updates).
  ErrorStateEkf& mutable_ekf() { return *ekf_; }
  const FilterStats& stats() const { return stats_; }
  const RunConfig& config() const { return config_; }
  const EkfOptions& options() const { return options_; }
  TrajectoryPoint Vehicle() const;
  Vec3 VehiclePosition() const;  // p_n + C_n_b l^b
  // frontend::Estimate: the state, and v_n + C_n_b (omega_nb^b x l^b),
  // omega_nb^b from the last corrected sample.
  const NavState& nav() const override { return ekf_->nav(); }
  const ImuErrors& errors() const override { return ekf_->errors(); }
  Vec3 VehicleVelocity() const override;

 private:
  void Initialize();
  void Step(const ImuSample& raw, bool after_gap);
  // The front end's measurements of the sample, in order.
  void ApplyEpoch(const frontend::UpdateEpoch& epoch);
  // The factor lambda >= 1 with r^T (lambda H P H^T + R)^-1 r = dof (at most
  // EkfOptions::max_inflation).
  double ConsistentInflation(const MeasVector& r, const MeasJacobian& H,
                             const MeasCovariance& R) const;
  // Linearises, gates (the kind's policy: frontend::MeasurementKind, a
  // streak of gate failures inflates P for wheel-speed/NHC, never for the
  // stationary ZUPT/ZIHR; header) and applies one measurement.
  bool Apply(const std::shared_ptr<const frontend::Measurement>& m);
  UpdateCounts* CountsOf(const frontend::MeasurementKind& kind);
  void Emit();
  // After each sample: distance and the epoch callback (none while re-acquiring).
  void EndOfSample(double t);
  // Wheel update under the divergence monitor (`measured_speed` from the
  // gyro; `m` null: the front end found no level vehicle frame).
  void MonitoredWheelUpdate(double t, double measured_speed,
                            const std::shared_ptr<const frontend::Measurement>& m);
  void ReportDivergence(double t, DivergenceReason reason, double value);
  // Gap / divergence: buffer ReacquisitionOptions::window seconds, then
  // re-initialise from them (wheel_reacquisition.h) and replay the rest.
  void BeginReacquisition(bool divergence);
  void FinishReacquisition();

  RunConfig config_;
  EkfOptions options_;
  factors::ErrorStateLayout layout_;
  std::unique_ptr<ErrorStateEkf> ekf_;
  frontend::FrontEnd front_;  // clock, windows, detector, measurement builders
  DivergenceMonitor monitor_;
  struct Reacquisition {
    bool active = false;
    bool divergence = false;      // false: after a gap
    bool velocity_known = false;  // the state before it is trusted (a gap, finite)
    double t_before = 0.0;        // [s] time of the last state before it
    Vec3 p_wheel_before = Vec3::Zero();
    Vec3 v_wheel_before = Vec3::Zero();
    Mat3 C_n_b_before = Mat3::Identity();
    double yaw_rate_before = 0.0;  // [rad/s]
    ImuSeries buffer;              // raw samples from the epoch of the fix
  } reacq_;
  ImuErrors initial_errors_;
  InitialStd initial_std_;
  Vec3 last_finite_p_wheel_ = Vec3::Zero();
  Mat3 last_finite_C_n_b_ = Mat3::Identity();
  double last_finite_t_ = 0.0;
  double odometer_ = 0.0;  // [m] signed wheel-gyro distance since initialisation
  struct Healthy {          // at the last wheel update accepted by the gate
    bool valid = false;
    Vec3 p_wheel = Vec3::Zero();
    Mat3 C_n_b = Mat3::Identity();
    double odometer = 0.0;
  } healthy_;
  bool have_axle_heading_ = false;
  double last_axle_heading_ = 0.0;  // [rad] heading of the axle in n
  double axle_heading_rate_ = 0.0;  // [rad/s] its smoothed rate (the vehicle's yaw rate)
  ImuSeries init_buffer_;
  std::vector<bool> init_buffer_gaps_;
  bool initialized_ = false;
  double gate_[kMaxMeasurementDim + 1] = {};  // chi-square gate by dof
  double next_output_ = 0.0;
  Vec3 last_vehicle_p_ = Vec3::Zero();
  EpochCallback callback_;
  MeasurementCallback measurement_callback_;
  FilterStats stats_;
};

// The filter's current epoch as the run's outputs take it
// (estimation/outputs.h): state, IMU errors, the std of every error-state
// entry from P and the vehicle point. Defined in filter_outputs.cc.
estimation::OutputEpoch FilterEpoch(const WheelInsFilter& filter);

}  // namespace ekf
}  // namespace wheelins
