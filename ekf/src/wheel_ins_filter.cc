// The Wheel-INS EKF driver; the sequence is in wheel_ins_filter.h.
#include "wheelins/ekf/wheel_ins_filter.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Cholesky>

#include "wheelins/core/error.h"
#include "wheelins/factors/error_state.h"
#include "wheelins/factors/model_util.h"
#include "filter_events.h"

namespace wheelins {
namespace ekf {
namespace {

// The original Wheel-INS layout has no static-period key: roll and pitch
// (and the gyro bias) come from the first second of data.
constexpr double kOriginalAlignmentDuration = 1.0;  // [s]
// Floor of the initial gyro-bias std after a static alignment.
constexpr double kStaticGyroBiasStdFloor = 1.0 * kDegPerHourToRadPerSec;
// Std of the unknown acceleration across a gap: the whole of gravity can
// point the wrong way for a spinning Wheel-IMU.
constexpr double kGapAccelStd = kDefaultGravity;  // [m/s^2]
constexpr double kYawRateTimeConstant = 0.2;  // [s] smoothing of the yaw rate before a gap
// Output epochs are due at multiples of output_interval on the data clock.
constexpr double kOutputTimeTolerance = 1e-9;  // [s]

using filter_internal::Fixed;
using filter_internal::kEventDecimals;

Vec3 Or(double configured, double fallback) {
  return Vec3::Constant(configured >= 0.0 ? configured : fallback);
}

RunEvent GapEvent(const ImuSample& after, const char* handling) {
  return {after.t, RunEventKind::kGap,
          "IMU gap of " + Fixed(after.dt, kEventDecimals) + " s (" +
              Fixed(after.t - after.dt, kEventDecimals) + " .. " + Fixed(after.t, kEventDecimals) +
              " s), " + handling};
}

}  // namespace

WheelInsFilter::WheelInsFilter(const RunConfig& config, const EkfOptions& options)
    : config_(config),
      options_(options),
      layout_(RunLayout(options, config, options.mode)),
      front_(config, FrontEndOptionsOf(options)),
      monitor_(options.divergence) {
  // Zero white noise leaves the covariance without process noise: it
  // collapses, every later innovation is rejected and the filter diverges.
  if (!(config_.imu_noise.arw > 0.0) || !(config_.imu_noise.vrw > 0.0)) {
    throw InputError(config_.config_path, "key imu_noise.arw / imu_noise.vrw",
                     "the EKF needs non-zero gyro and accelerometer white noise "
                     "(exact simulated data: give the filter a small tuning value)");
  }
  if (config_.original_layout && !config_.initial.attitude_rpy &&
      config_.initial.static_duration <= 0.0) {
    config_.initial.static_duration = kOriginalAlignmentDuration;
  }
  ekf_ = std::make_unique<ErrorStateEkf>(config_.mechanization, config_.imu_noise, layout_);
  ekf_->set_first_estimate_jacobians(options_.first_estimate_jacobians);
  for (int m = 1; m <= kMaxMeasurementDim; ++m) gate_[m] = options_.GateThreshold(m);
}

WheelInsFilter::~WheelInsFilter() = default;

void WheelInsFilter::SetOdometer(const OdoSeries& odo) { front_.SetOdometer(odo); }

void WheelInsFilter::AddSource(std::shared_ptr<frontend::MeasurementSource> source) {
  stats_.extension.emplace_back(&source->kind(), UpdateCounts());
  front_.AddSource(std::move(source));
}

void WheelInsFilter::AddImu(const ImuSample& raw_in, bool after_gap) {
  ImuSample raw = raw_in;
  raw.gyro += options_.raw_gyro_offset;
  if (initialized_) {
    Step(raw, after_gap);
    return;
  }
  init_buffer_.push_back(raw);
  init_buffer_gaps_.push_back(after_gap);
  // The first sample of a record has no known interval (dt = 0: a config
  // whose start time precedes the data). For the static alignment it still
  // measures f and omega: give it the interval of the next sample, so that
  // the alignment does not depend on whether a record precedes the start
  // (issue 12: a static period cut to its first sample held "no interval").
  if (init_buffer_.size() == 2 && !(init_buffer_.front().dt > 0.0) && !after_gap) {
    init_buffer_.front().dt = raw.dt;
  }
  const double t0 = init_buffer_.front().t;
  const double need = config_.initial.static_duration;
  if (raw.t >= t0 + need) Initialize();
}

void WheelInsFilter::Finish() {
  while (reacq_.active) FinishReacquisition();
  if (!initialized_) {
    if (init_buffer_.empty()) {
      throw InputError(config_.imu.path, "", "no IMU samples");
    }
    throw InputError(config_.config_path, "key initial.static_duration",
                     "the data (" + std::to_string(init_buffer_.back().t - init_buffer_.front().t) +
                         " s) ends before the static period of " +
                         std::to_string(config_.initial.static_duration) + " s is covered");
  }
  LOG(INFO) << "EKF: " << stats_.imu_samples << " samples, wheel/odometer updates "
            << stats_.wheel.accepted << " accepted / " << stats_.wheel.rejected
            << " rejected by the chi-square gate, ZUPT " << stats_.zupt.accepted << " / "
            << stats_.zupt.rejected << ", ZIHR " << stats_.zihr.accepted << " / "
            << stats_.zihr.rejected << ", gaps " << stats_.gaps << ", re-acquisitions "
            << stats_.reacquisitions;
  if (stats_.Diverged()) {
    LOG(ERROR) << "EKF: the run DIVERGED " << stats_.divergences.size()
               << " time(s), first at t = " << stats_.divergences.front().t << " s ("
               << DivergenceReasonName(stats_.divergences.front().reason)
               << "); each was recovered by re-initialisation";
  }
}

void WheelInsFilter::Initialize() {
  estimation::Mode mode = options_.mode;
  estimation::StationaryOptions check = options_.stationary;
  check.vrw = config_.imu_noise.vrw;
  stats_.alignment = estimation::InitialAlignment(config_, mode, init_buffer_, check);
  ImuErrors errors = stats_.alignment.errors;
  if (!options_.init_gyro_bias) errors.bg.setZero();
  // Data that start in motion (the stationary check cut the static period
  // to less than one detector window: e.g. an original-layout config, whose
  // one-second period is the program's convention): the mean rate of that
  // stub is the wheel's spin, not a bias, and its specific force is not
  // gravity. The gyro bias starts at zero with the class std, and the
  // attitude and speed are re-acquired from the first window of data as
  // after a gap (wheel_reacquisition.h). Whatever ekf.gap_reacquisition says
  // (it chooses how gaps are handled): a one-sample "alignment" of a
  // spinning wheel is no alternative (its spin taken for a gyro bias: the
  // smoke route moving from its first sample diverged 16 times, 1540 m
  // dead-reckoned of its 65).
  const bool moving_start =
      options_.mode == estimation::Mode::kWheelImu && stats_.alignment.from_static && !stats_.alignment.attitude_from_config &&
      stats_.alignment.static_used + kOutputTimeTolerance <
          std::min(config_.initial.static_duration, options_.stationary.window);
  if (moving_start) errors.bg.setZero();
  const ImuNoise& n = config_.imu_noise;
  InitialStd sd;
  sd.position = config_.initial.position_std;
  sd.velocity = config_.initial.velocity_std;
  // attitude_std is given as roll, pitch, yaw; phi is resolved in n: the
  // yaw std goes to the vertical axis, roll/pitch to the horizontal ones
  // (the larger of the two on both, as the heading of the IMU is unknown).
  const double tilt_std = std::max(config_.initial.attitude_std.x(), config_.initial.attitude_std.y());
  sd.attitude = Vec3(tilt_std, tilt_std, config_.initial.attitude_std.z());
  sd.gyro_bias = Or(options_.init_gyro_bias_std, n.gb_std);
  if (stats_.alignment.from_static && options_.init_gyro_bias && !moving_start &&
      options_.init_gyro_bias_std < 0.0) {
    const double static_std =
        n.arw / std::sqrt(std::max(stats_.alignment.static_used, 1e-3));
    sd.gyro_bias = Vec3::Constant(std::max(static_std, kStaticGyroBiasStdFloor));
  }
  sd.accel_bias = Or(options_.init_accel_bias_std, n.ab_std);
  sd.gyro_scale = Or(options_.init_gyro_scale_std, n.gs_std);
  sd.accel_scale = Or(options_.init_accel_scale_std, n.as_std);
  sd.gyro_axle_coupling = options_.init_gyro_axle_coupling_std;
  ekf_->Initialize(stats_.alignment.nav, errors, sd);
  // The detector's thresholds: at least kRestFactor x the statistics of the
  // static alignment period (stationary_detector.h).
  if (stats_.alignment.from_static)
    front_.SetRestStatistics(stats_.alignment.rest_gyro_rms, stats_.alignment.rest_accel_std);
  initial_errors_ = errors;
  initial_std_ = sd;
  initialized_ = true;
  stats_.first_time = stats_.alignment.nav.t;
  stats_.last_time = stats_.first_time;
  front_.Start(stats_.first_time);
  next_output_ = stats_.first_time;
  last_vehicle_p_ = VehiclePosition();
  LOG(INFO) << "EKF initialised at t = " << stats_.first_time << " s ("
            << (stats_.alignment.attitude_from_config ? "configured attitude" : "static alignment")
            << ", rpy [deg] " << (EulerFromQuat(stats_.alignment.nav.q_n_b) * kRadToDeg).transpose()
            << ", gyro bias [deg/h] " << (errors.bg / kDegPerHourToRadPerSec).transpose() << ")";
  Emit();  // the initial epoch
  if (moving_start) {
    LOG(WARNING) << "the data start in motion (static period cut to "
                 << stats_.alignment.static_used
                 << " s): attitude about the axle and tilt from gravity, speed from the wheel "
                    "gyro over the first "
                 << options_.reacquisition.window << " s of data, gyro bias from zero";
    BeginReacquisition(false);
    reacq_.velocity_known = false;
    reacq_.yaw_rate_before = 0.0;
  }
  // Replay the buffered samples after the first (its interval lies before t0).
  ImuSeries buffer;
  buffer.swap(init_buffer_);
  std::vector<bool> gaps;
  gaps.swap(init_buffer_gaps_);
  for (std::size_t i = 1; i < buffer.size(); ++i) Step(buffer[i], gaps[i]);
}

Vec3 WheelInsFilter::VehiclePosition() const {
  const Vec3& l_b = options_.mode == estimation::Mode::kWheelImu ? config_.installation.lever_arm_b
                                                     : config_.body.lever_arm_b;
  return ekf_->nav().p_n + ekf_->nav().C_n_b() * l_b;
}

Vec3 WheelInsFilter::VehicleVelocity() const {
  const Vec3& l_b = options_.mode == estimation::Mode::kWheelImu ? config_.installation.lever_arm_b
                                                     : config_.body.lever_arm_b;
  const Mat3 C_n_b = ekf_->nav().C_n_b();
  const Vec3 omega_nb_b =
      ekf_->corrected().gyro - C_n_b.transpose() * config_.mechanization.omega_ie_n();
  return ekf_->nav().v_n + C_n_b * omega_nb_b.cross(l_b);
}

TrajectoryPoint WheelInsFilter::Vehicle() const {
  return estimation::VehiclePoint(ekf_->nav(), ekf_->errors(), ekf_->corrected(), config_, options_.mode);
}

void WheelInsFilter::Step(const ImuSample& raw, bool after_gap) {
  if (reacq_.active) {
    if (!after_gap) {
      reacq_.buffer.push_back(raw);
      if (raw.t - reacq_.buffer.front().t >= options_.reacquisition.window - kOutputTimeTolerance) {
        FinishReacquisition();
      }
      return;
    }
    while (reacq_.active) FinishReacquisition();  // a new gap ends the window early
  }
  if (after_gap && options_.mode == estimation::Mode::kWheelImu && options_.gap_reacquisition) {
    ++stats_.gaps;
    stats_.gap_time += raw.dt;
    stats_.events.push_back(GapEvent(raw, "re-acquired"));
    LOG(WARNING) << "IMU gap of " << raw.dt << " s before t = " << raw.t
                 << " s: the wheel angle is lost; re-acquiring the attitude about the axle from "
                    "gravity and the speed from the wheel gyro over the next "
                 << options_.reacquisition.window << " s";
    BeginReacquisition(false);
    reacq_.buffer.push_back(raw);
    return;
  }
  const Vec3 v_prev = VehicleVelocity();
  ekf_->Predict(raw, after_gap);
  if (!after_gap) odometer_ += config_.installation.WheelSpeed(ekf_->corrected().gyro) * raw.dt;
  ++stats_.imu_samples;
  stats_.last_time = raw.t;
  if (after_gap) {
    ++stats_.gaps;
    stats_.gap_time += raw.dt;
    stats_.events.push_back(GapEvent(raw, "predicted across"));
    LOG(WARNING) << "IMU gap of " << raw.dt << " s before t = " << raw.t
                 << " s: prediction only across it, windows cleared";
    front_.ClearWindows();
    front_.MarkClock(raw.t);
    // Across a gap the one sample after it stands for the whole interval:
    // the specific force of a spinning wheel turns meanwhile, so the
    // prediction error is not covered by F and Q. Inflate P by an unknown
    // acceleration of std kGapAccelStd over the gap, and let the first
    // update after it pass the gate.
    const double gap = raw.dt;
    const double sv = kGapAccelStd * gap;
    const double sp = 0.5 * kGapAccelStd * gap * gap;
    ekf_->AddVariance(factors::kVel, Vec3::Constant(sv * sv));
    ekf_->AddVariance(factors::kPos, Vec3::Constant(sp * sp));
    stats_.wheel.consecutive_rejections = options_.max_consecutive_rejections;
  } else {
    ApplyEpoch(front_.Add(raw, v_prev, *this));
  }
  if (!reacq_.active) {
    double value = 0.0;
    const DivergenceReason reason = monitor_.CheckState(ekf_->nav(), &value);
    if (reason != DivergenceReason::kNone) ReportDivergence(raw.t, reason, value);
  }
  EndOfSample(raw.t);
}

void WheelInsFilter::EndOfSample(double t) {
  if (reacq_.active) return;  // no epoch of a state being re-acquired
  const Vec3 p = VehiclePosition();
  if (p.allFinite() && last_vehicle_p_.allFinite()) stats_.distance += (p - last_vehicle_p_).norm();
  last_vehicle_p_ = p;
  if (p.allFinite() && ekf_->nav().q_n_b.coeffs().allFinite()) {
    // The vehicle's yaw rate from the heading of the axle (not moved by the
    // wheel's rotation; (C_n_b omega).z would take spin x axle tilt for yaw),
    // smoothed over kYawRateTimeConstant: the heading across a gap.
    const Vec3 a_n = ekf_->nav().C_n_b() * config_.installation.axle_b();
    const double heading = std::atan2(a_n.y(), a_n.x());
    const double dt = t - last_finite_t_;
    if (have_axle_heading_ && dt > 0.0 && dt <= config_.imu.max_gap) {
      const double rate = WrapPi(heading - last_axle_heading_) / dt;
      const double w = std::min(1.0, dt / kYawRateTimeConstant);
      axle_heading_rate_ += w * (rate - axle_heading_rate_);
    }
    last_axle_heading_ = heading;
    have_axle_heading_ = true;
    last_finite_t_ = t;
    last_finite_p_wheel_ = p;
    last_finite_C_n_b_ = ekf_->nav().C_n_b();
  }
  if (options_.output_interval <= 0.0) {
    Emit();
  } else if (t >= next_output_ - kOutputTimeTolerance) {
    Emit();
    while (next_output_ <= t + kOutputTimeTolerance) next_output_ += options_.output_interval;
  }
}

void WheelInsFilter::ApplyEpoch(const frontend::UpdateEpoch& epoch) {
  if (epoch.stationary) ++stats_.stationary_epochs;
  std::size_t next = 0;
  if (epoch.wheel || epoch.wheel_degenerate) {
    // The wheel-speed/NHC measurement is the epoch's first (front_end.h).
    MonitoredWheelUpdate(epoch.t, epoch.speed,
                         epoch.wheel ? epoch.measurements[next++] : nullptr);
  }
  // (A divergence found by the wheel update re-initialises: nothing more.)
  for (; next < epoch.measurements.size() && !reacq_.active; ++next) {
    Apply(epoch.measurements[next]);
  }
}

void WheelInsFilter::MonitoredWheelUpdate(double t, double measured_speed,
                                          const std::shared_ptr<const frontend::Measurement>& m) {
  Mat3 C_n_v;
  if (factors::LevelVehicleFromAxle<double>(ekf_->nav().C_n_b(), config_.installation.C_w_b(),
                                            config_.installation.axle, &C_n_v)) {
    const double speed_error = (C_n_v.transpose() * VehicleVelocity()).x() - measured_speed;
    if (monitor_.CheckSpeedError(speed_error) != DivergenceReason::kNone) {
      ReportDivergence(t, DivergenceReason::kSpeedError, speed_error);
      return;
    }
  }
  const auto passed_gate = [this] {
    return stats_.wheel.accepted - stats_.wheel.forced - stats_.wheel.inflated;
  };
  const std::int64_t by_gate = passed_gate();
  if (m != nullptr) {
    Apply(m);
  } else {
    ++stats_.wheel.degenerate;
  }
  double value = 0.0;
  const bool accepted_by_gate = passed_gate() > by_gate;
  if (accepted_by_gate) {
    // The last healthy state, from which a divergence is re-initialised.
    healthy_.valid = true;
    healthy_.p_wheel = VehiclePosition();
    healthy_.C_n_b = ekf_->nav().C_n_b();
    healthy_.odometer = odometer_;
  }
  const DivergenceReason reason = monitor_.AfterWheelUpdate(accepted_by_gate, &value);
  if (reason != DivergenceReason::kNone) ReportDivergence(t, reason, value);
}

UpdateCounts* WheelInsFilter::CountsOf(const frontend::MeasurementKind& kind) {
  if (&kind == &frontend::WheelNhcKind() || &kind == &frontend::OdoNhcKind()) {
    return &stats_.wheel;
  }
  if (&kind == &frontend::ZuptKind()) return &stats_.zupt;
  if (&kind == &frontend::ZihrKind()) return &stats_.zihr;
  for (auto& [k, counts] : stats_.extension) {
    if (k == &kind) return &counts;
  }
  stats_.extension.emplace_back(&kind, UpdateCounts());
  return &stats_.extension.back().second;
}

bool WheelInsFilter::Apply(const std::shared_ptr<const frontend::Measurement>& m) {
  UpdateCounts* counts = CountsOf(m->kind());
  MeasVector r;
  MeasJacobian Hm;
  MeasCovariance R;
  if (!m->Linearize(ekf_->nav(), ekf_->errors(), config_.installation, layout_, &r, &Hm, &R)) {
    ++counts->degenerate;
    return false;
  }
  ++counts->attempted;
  // After max_consecutive_rejections rejections in a row the gate is
  // skipped once (logged): a filter that has drifted away must not lock
  // itself out of every measurement.
  const bool force = options_.max_consecutive_rejections > 0 &&
                     counts->consecutive_rejections >= options_.max_consecutive_rejections;
  if (force) {
    LOG(WARNING) << "t = " << ekf_->nav().t << " s: " << counts->consecutive_rejections
                 << " consecutive updates rejected; accepting this one without the gate";
    ++counts->forced;
  }
  const double gate = force || !m->kind().gated ? 0.0 : gate_[r.size()];
  UpdateResult res = ekf_->Update(r, Hm, R, gate);
  // Consistency inflation (header): a streak of gate failures says P is too
  // small for the data, not that the measurements are wrong.
  const bool inflate = m->kind().inflation == frontend::Inflation::kAllowed && !res.accepted &&
                       !force && std::isfinite(res.nis) &&
                       options_.inflation_after_rejections > 0 &&
                       counts->consecutive_rejections + 1 >= options_.inflation_after_rejections;
  if (inflate) {
    const double lambda = ConsistentInflation(r, Hm, R);
    LOG(WARNING) << "t = " << ekf_->nav().t << " s: " << counts->consecutive_rejections + 1
                 << " consecutive updates failed the gate (NIS " << res.nis
                 << "): P is too small for the data, inflated by " << lambda;
    ekf_->ScaleCovariance(lambda);
    res = ekf_->Update(r, Hm, R, 0.0);
    if (res.accepted) {
      ++counts->inflated;
      counts->max_inflation = std::max(counts->max_inflation, lambda);
    }
  }
  if (measurement_callback_) measurement_callback_({m, res.accepted});
  if (res.accepted) {
    ++counts->accepted;
    counts->nis_sum += res.nis;
    counts->consecutive_rejections = 0;
  } else {
    ++counts->rejected;
    ++counts->consecutive_rejections;
  }
  return res.accepted;
}

double WheelInsFilter::ConsistentInflation(const MeasVector& r, const MeasJacobian& H,
                                           const MeasCovariance& R) const {
  const MeasCovariance A = H * ekf_->P() * H.transpose();
  const double target = static_cast<double>(r.size());
  const auto nis = [&](double lambda) {
    const MeasCovariance S = lambda * A + R;
    const Eigen::LLT<MeasCovariance> llt(0.5 * (S + S.transpose()));
    return llt.info() == Eigen::Success ? r.dot(llt.solve(r))
                                        : std::numeric_limits<double>::infinity();
  };
  // The NIS falls monotonically with lambda: bisection in log(lambda).
  double lo = 0.0, hi = std::log(options_.max_inflation);
  if (nis(options_.max_inflation) >= target) return options_.max_inflation;
  constexpr int kBisections = 50;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    (nis(std::exp(mid)) > target ? lo : hi) = mid;
  }
  return std::exp(hi);
}

void WheelInsFilter::Emit() {
  if (callback_) callback_(*this);
}

}  // namespace ekf
}  // namespace wheelins
