// Options of the Wheel-INS EKF, read from the `ekf:` section of a native
// configuration (docs/config.md, "EKF"); an original Wheel-INS config has
// no such section and gets the defaults below. Units in the file are the
// ones people write (deg/s, deg/h, mGal, ppm), converted here with the
// constants of wheelins/core/conventions.h.
#pragma once

#include <string>

#include "wheelins/core/config.h"
#include "wheelins/ekf/divergence_monitor.h"
#include "wheelins/ekf/error_state_ekf.h"
#include "wheelins/ekf/wheel_reacquisition.h"
#include "wheelins/estimation/initialization.h"
#include "wheelins/estimation/stationary_detector.h"
#include "wheelins/frontend/front_end.h"

namespace wheelins {
namespace ekf {

constexpr bool kDefaultEstimateGyroAxleCoupling = false;
constexpr double kDefaultGyroAxleCouplingStd = 0.1 * kDegToRad;  // [rad]

struct EkfOptions {
  // "auto" | "wheel_imu" | "odo_ins". auto: ODO/INS when the config has an
  // odometer and no wheel installation (a body-IMU config), else Wheel-IMU.
  estimation::Mode mode = estimation::Mode::kWheelImu;
  bool mode_auto = true;
  int state_dim = factors::kFull;  // 21, 15 or 9 (paper Section IV-B)

  // Chi-square innovation gate: reject an update whose NIS exceeds the
  // `gate_probability` quantile of chi2(m). gating false: accept all.
  bool gating = true;
  double gate_probability = 0.9999;
  // After this many rejections in a row of one kind of update, the next is
  // accepted without the gate (0: never).
  int max_consecutive_rejections = 10;
  // Consistency inflation (wheel_ins_filter.h): when this many updates of
  // one kind in a row fail the gate, P is too small for the data (a tuning
  // that under-states a sensor error, e.g. a gyro scale factor far above
  // imu_noise.gs_std: the wheel angle then drifts at s omega_spin): P is
  // multiplied by the factor lambda in [1, max_inflation] that brings the
  // update's NIS down to its dof, and the update is applied (0: never).
  // Wheel-speed/NHC updates only: ZUPT/ZIHR failures say the stationarity
  // decision is wrong, not P.
  int inflation_after_rejections = 2;
  double max_inflation = 100.0;  // [-] per inflated update

  // Initial gyro bias from the mean rate of the static period (paper
  // Section IV-A). false: start from zero (the paper's "no initbg", Fig. 6).
  bool init_gyro_bias = true;
  // A constant added to every raw gyro sample [rad/s] (the gyro-bias
  // experiment of paper Fig. 6: 10x / 50x the Earth rate). Default 0.
  Vec3 raw_gyro_offset = Vec3::Zero();

  // Initial std of the IMU-error states; negative = the Gauss-Markov std of
  // imu_noise (gb_std, ab_std, gs_std, as_std). When the gyro bias comes
  // from the static period its initial std is
  // max(arw / sqrt(static_duration), static_gyro_bias_std_floor).
  double init_gyro_bias_std = -1.0;   // [rad/s]
  double init_accel_bias_std = -1.0;  // [m/s^2]
  double init_gyro_scale_std = -1.0;  // [-]
  double init_accel_scale_std = -1.0; // [-]

  // Gyro axle coupling (factors/error_state.h, kNg): estimate the two
  // elements of the gyro non-orthogonality that couple the spin rate into
  // the other two axes, as random constants from 0 with this initial std.
  // Wheel-IMU mode with the 21-state layout only (23 states); ignored in
  // ODO/INS mode (a body IMU does not spin). docs/ekf.md, "Gyro axle
  // coupling", gives the evidence for the default.
  bool estimate_gyro_axle_coupling = kDefaultEstimateGyroAxleCoupling;
  double init_gyro_axle_coupling_std = kDefaultGyroAxleCouplingStd;  // [rad]

  // Stationary detector and the updates it triggers (at the update interval
  // of the wheel-speed updates, instead of them).
  estimation::StationaryOptions stationary;
  bool zupt = true;
  double zupt_std = 0.01;             // [m/s] per axis
  // ZIHR as a zero heading RATE (factors::ZihrRateModel): the raw gyro
  // averaged over the update interval, std sqrt(arw^2 / T + zihr_rate_std^2).
  bool zihr = true;
  double zihr_rate_std = 0.0;         // [rad/s] added to the gyro-noise std

  // Wheel-IMU NHC on sloped roads (factors::WheelNhcModel::road_slope_std):
  // the std of the unseen road pitch; the vertical and speed rows get the
  // noise V sin(s), V (1 - cos(s)) at the measured speed V. 0: level roads
  // (the paper's model). Default 3 deg (a 5 % grade, the RMS of ordinary
  // road grades; docs/models.md).
  double road_slope_std = 3.0 * kDegToRad;  // [rad]

  // Compare the window-averaged wheel speed with the window-averaged
  // predicted velocity (wheel_ins_filter.h); false = the original program's
  // comparison with the velocity at the update time.
  bool speed_lag_compensation = true;

  // First-estimate transition out of every update (error_state_ekf.h): keeps
  // the unobservable heading direction out of the filter's information.
  // docs/ekf.md "First-estimate Jacobians".
  bool first_estimate_jacobians = false;

  // Wheel-IMU mode: after a gap in the data, re-acquire the attitude about
  // the axle from gravity and the speed from the wheel gyro over
  // `reacquisition.window` seconds (wheel_reacquisition.h) instead of
  // predicting through the gap; false: predict through it (P inflated).
  // Gaps only: data that start in motion are re-acquired either way.
  bool gap_reacquisition = true;
  ReacquisitionOptions reacquisition;
  // Divergence monitor (divergence_monitor.h); a divergence re-initialises
  // the filter as after a gap (IMU-error states back to their initial
  // values) and is reported in FilterStats::divergences.
  DivergenceOptions divergence;

  // Output every `output_interval` seconds (0: every IMU sample).
  double output_interval = 0.0;

  double GateThreshold(int dof) const;  // <= 0 when gating is off
};

// Reads the `ekf` section (`section` may be an absent Child: defaults).
// Unknown keys are reported by the root's CheckNoUnknownKeys().
EkfOptions ReadEkfOptions(const ConfigReader& section);

// The front end's decision keys of the options (frontend/front_end.h).
frontend::FrontEndOptions FrontEndOptionsOf(const EkfOptions& options);

using estimation::ModeName;  // estimation/initialization.h

// The mode of a run: options.mode, or for "auto" the rule above.
estimation::Mode ResolveMode(const EkfOptions& options, const RunConfig& config);

// The error-state layout of a run in `mode`: state_dim, plus the gyro axle
// coupling of the installation's nominal axle (C_w0_b^T e_x) when
// estimate_gyro_axle_coupling and Wheel-IMU mode.
factors::ErrorStateLayout RunLayout(const EkfOptions& options, const RunConfig& config, estimation::Mode mode);

}  // namespace ekf
}  // namespace wheelins
