// The `ekf:` configuration section; keys, units and defaults in
// docs/config.md ("EKF") and ekf_options.h.
#include "wheelins/ekf/ekf_options.h"

#include "wheelins/ekf/chi_square.h"

namespace wheelins {
namespace ekf {
namespace {
constexpr double kMaxWindow = 1e4;        // [s]
constexpr double kMaxRateDegPerSec = 1e3; // [deg/s]
constexpr double kMaxAccel = 1e3;         // [m/s^2]
constexpr double kMaxSpeed = 1e3;         // [m/s]
constexpr double kMaxOffsetDegPerHour = 1e7;
constexpr double kMaxStdConfig = 1e9;     // std in config units
constexpr double kMinGateProbability = 0.5;
constexpr double kMaxGateProbability = 1.0 - 1e-12;
constexpr double kMaxInflation = 1e6;     // covariance factor per inflated update
constexpr double kMaxSlopeDeg = 45.0;      // road slope std [deg]
constexpr double kMinReacquisitionWindow = 0.02;  // [s] a few samples
constexpr double kMaxCouplingStdDeg = 10.0;        // [deg] initial std of the axle coupling
}  // namespace

double EkfOptions::GateThreshold(int dof) const {
  if (!gating) return 0.0;
  return ChiSquareQuantile(dof, gate_probability);
}

estimation::Mode ResolveMode(const EkfOptions& options, const RunConfig& config) {
  if (!options.mode_auto) return options.mode;
  const bool has_wheel = config.installation.wheel_radius > 0.0;
  return (!config.odometer_path.empty() && !has_wheel) ? estimation::Mode::kOdoIns : estimation::Mode::kWheelImu;
}

frontend::FrontEndOptions FrontEndOptionsOf(const EkfOptions& o) {
  frontend::FrontEndOptions f;
  f.mode = o.mode;
  f.stationary = o.stationary;
  f.zupt = o.zupt;
  f.zupt_std = o.zupt_std;
  f.zihr = o.zihr;
  f.zihr_rate_std = o.zihr_rate_std;
  f.road_slope_std = o.road_slope_std;
  f.speed_lag_compensation = o.speed_lag_compensation;
  return f;
}


factors::ErrorStateLayout RunLayout(const EkfOptions& options, const RunConfig& config, estimation::Mode mode) {
  if (options.estimate_gyro_axle_coupling && mode == estimation::Mode::kWheelImu &&
      options.state_dim == factors::kFull) {
    return factors::ErrorStateLayout::WithAxleCoupling(config.installation.C_w0_b.transpose() *
                                                       Vec3::UnitX());
  }
  return factors::ErrorStateLayout::FromDim(options.state_dim);
}

EkfOptions ReadEkfOptions(const ConfigReader& s) {
  EkfOptions o;
  const std::string mode = s.Choice("mode", "auto", {"auto", "wheel_imu", "odo_ins"});
  o.mode_auto = mode == "auto";
  o.mode = mode == "odo_ins" ? estimation::Mode::kOdoIns : estimation::Mode::kWheelImu;
  o.state_dim = s.Integer("state_dim", factors::kFull, factors::kDimNav, factors::kFull);
  if (!factors::ErrorStateLayout::IsValidDim(o.state_dim)) {
    throw s.Error("state_dim", "must be 21, 15 or 9, got " + std::to_string(o.state_dim));
  }
  o.gating = s.Bool("gating", o.gating);
  o.gate_probability =
      s.Number("gate_probability", o.gate_probability, kMinGateProbability, kMaxGateProbability);
  o.max_consecutive_rejections =
      s.Integer("max_consecutive_rejections", o.max_consecutive_rejections, 0, 1000000);
  o.inflation_after_rejections =
      s.Integer("inflation_after_rejections", o.inflation_after_rejections, 0, 1000000);
  o.max_inflation = s.Number("max_inflation", o.max_inflation, 1.0, kMaxInflation);
  o.init_gyro_bias = s.Bool("init_gyro_bias", o.init_gyro_bias);
  o.raw_gyro_offset = s.Vector3("raw_gyro_offset", Vec3::Zero(), -kMaxOffsetDegPerHour,
                                kMaxOffsetDegPerHour) *
                      kDegPerHourToRadPerSec;

  const ConfigReader init = s.Child("initial_std");
  if (init.Has("gyro_bias")) {
    o.init_gyro_bias_std = init.Number("gyro_bias", 0.0, kMaxStdConfig) * kDegPerHourToRadPerSec;
  }
  if (init.Has("accel_bias")) {
    o.init_accel_bias_std = init.Number("accel_bias", 0.0, kMaxStdConfig) * kMilliGalToMPerSec2;
  }
  if (init.Has("gyro_scale")) {
    o.init_gyro_scale_std = init.Number("gyro_scale", 0.0, kMaxStdConfig) * kPpm;
  }
  if (init.Has("accel_scale")) {
    o.init_accel_scale_std = init.Number("accel_scale", 0.0, kMaxStdConfig) * kPpm;
  }
  // The coupling needs the full 21 states (it follows s_a); by default it is
  // on only there, and asking for it with 15 or 9 states is an error.
  const bool coupling_given = s.Has("estimate_gyro_axle_coupling");
  o.estimate_gyro_axle_coupling =
      s.Bool("estimate_gyro_axle_coupling",
             kDefaultEstimateGyroAxleCoupling && o.state_dim == factors::kFull);
  if (coupling_given && o.estimate_gyro_axle_coupling && o.state_dim != factors::kFull) {
    throw s.Error("estimate_gyro_axle_coupling",
                  "the gyro axle-coupling states need state_dim 21 (they follow s_a), got "
                  "state_dim " + std::to_string(o.state_dim));
  }
  o.init_gyro_axle_coupling_std =
      init.Number("gyro_axle_coupling", kDefaultGyroAxleCouplingStd * kRadToDeg, 0.0,
                  kMaxCouplingStdDeg) *
      kDegToRad;

  const ConfigReader st = s.Child("stationary");
  o.stationary.enabled = st.Bool("enabled", o.stationary.enabled);
  o.stationary.window = st.Number("window", o.stationary.window, 0.0, kMaxWindow);
  if (o.stationary.enabled && !(o.stationary.window > 0.0)) {
    throw st.Error("window", "must be > 0 s while the stationary detector is enabled (an empty "
                             "window never detects a stop; set enabled: false to switch it off)");
  }
  o.stationary.gyro_rms_max =
      st.Number("gyro_rms_max", o.stationary.gyro_rms_max * kRadToDeg, 0.0, kMaxRateDegPerSec) *
      kDegToRad;
  o.stationary.accel_std_max =
      st.Number("accel_std_max", o.stationary.accel_std_max, -1.0, kMaxAccel);
  o.stationary.speed_max = st.Number("speed_max", o.stationary.speed_max, 0.0, kMaxSpeed);
  o.zupt = st.Bool("zupt", o.zupt);
  o.zupt_std = st.Number("zupt_std", o.zupt_std, 1e-6, kMaxSpeed);
  o.zihr = st.Bool("zihr", o.zihr);
  o.zihr_rate_std = st.Number("zihr_rate_std", o.zihr_rate_std / kDegPerHourToRadPerSec, 0.0,
                              kMaxOffsetDegPerHour) *
                    kDegPerHourToRadPerSec;
  o.road_slope_std =
      s.Number("road_slope_std", o.road_slope_std * kRadToDeg, 0.0, kMaxSlopeDeg) * kDegToRad;

  o.speed_lag_compensation = s.Bool("speed_lag_compensation", o.speed_lag_compensation);
  o.first_estimate_jacobians = s.Bool("first_estimate_jacobians", o.first_estimate_jacobians);
  o.gap_reacquisition = s.Bool("gap_reacquisition", o.gap_reacquisition);
  o.reacquisition.window =
      s.Number("reacquisition_window", o.reacquisition.window, kMinReacquisitionWindow, kMaxWindow);
  const ConfigReader dv = s.Child("divergence");
  o.divergence.enabled = dv.Bool("enabled", o.divergence.enabled);
  o.divergence.rejection_streak =
      dv.Integer("rejection_streak", o.divergence.rejection_streak, 0, 1000000);
  o.divergence.speed_error = dv.Number("speed_error", o.divergence.speed_error, 0.0, kMaxSpeed);
  o.divergence.max_speed = dv.Number("max_speed", o.divergence.max_speed, 0.0, kMaxSpeed);
  o.output_interval = s.Number("output_interval", o.output_interval, 0.0, kMaxWindow);
  return o;
}

}  // namespace ekf
}  // namespace wheelins
