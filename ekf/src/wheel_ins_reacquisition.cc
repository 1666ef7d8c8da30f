// The Wheel-INS filter's recovery (wheel_ins_filter.h "Gaps",
// "Divergence"): a divergence reported, and the re-acquisition of the state
// after a gap or a divergence from the buffered samples
// (wheel_reacquisition.h). The rest of the filter is in wheel_ins_filter.cc.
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
#include "wheelins/factors/odo_nhc.h"
#include "wheelins/factors/wheel_measurement.h"
#include "wheelins/factors/wheel_nhc.h"
#include "wheelins/factors/zihr.h"
#include "wheelins/factors/zupt.h"
#include "filter_events.h"

namespace wheelins {
namespace ekf {
namespace {

using filter_internal::Fixed;
using filter_internal::kEventDecimals;

// Re-acquisition after a gap or a divergence (FinishReacquisition): the
// opened covariance.
constexpr double kReacqAccelStd = 1.0;            // [m/s^2] unknown vehicle acceleration in the gap
constexpr double kReacqYawRateStd = 0.05;         // [rad/s] unknown yaw-rate change in the gap
constexpr double kReacqSpeedStd = 0.1;            // [m/s] speed of the fix
constexpr double kReacqSpeedStdRelative = 0.02;   // [-] of the speed (scale, slip)
constexpr double kReacqTiltStd = 2.0 * kDegToRad; // [rad] wheel angle and axle tilt of the fix
constexpr double kDivergenceHeadingStd = 5.0 * kDegToRad;  // [rad] added after a divergence

// The monitor's value with its unit (divergence_monitor.h, DivergenceEvent).
std::string DivergenceValueText(DivergenceReason reason, double value) {
  switch (reason) {
    case DivergenceReason::kImpossibleSpeed: return " (|v| " + Fixed(value, 3) + " m/s)";
    case DivergenceReason::kSpeedError: return " (by " + Fixed(value, 3) + " m/s)";
    case DivergenceReason::kRejectionStreak: return " (" + Fixed(value, 0) + " updates)";
    case DivergenceReason::kNonFinite:
    case DivergenceReason::kNone: break;
  }
  return "";
}

}  // namespace

void WheelInsFilter::ReportDivergence(double t, DivergenceReason reason, double value) {
  DivergenceEvent e;
  e.t = t;
  e.reason = reason;
  e.value = value;
  stats_.divergences.push_back(e);
  stats_.events.push_back({t, RunEventKind::kDivergence,
                           DivergenceReasonName(reason) + DivergenceValueText(reason, value) +
                               "; IMU errors reset, re-initialised"});
  LOG(ERROR) << "EKF DIVERGENCE at t = " << t << " s (" << DivergenceReasonName(reason) << ", "
             << value << "): re-initialising from the wheel gyro speed and gravity over the next "
             << options_.reacquisition.window << " s, IMU errors reset, P opened";
  BeginReacquisition(true);
}

void WheelInsFilter::BeginReacquisition(bool divergence) {
  reacq_.active = true;
  reacq_.divergence = divergence;
  reacq_.buffer.clear();
  const NavState& nav = ekf_->nav();
  reacq_.t_before = nav.t;
  const Vec3 p = VehiclePosition();
  const Vec3 v = VehicleVelocity();
  const bool finite = p.allFinite() && v.allFinite() && nav.q_n_b.coeffs().allFinite();
  reacq_.p_wheel_before = finite ? p : last_finite_p_wheel_;
  reacq_.C_n_b_before = finite ? nav.C_n_b() : last_finite_C_n_b_;
  if (divergence && healthy_.valid) {
    // The state since the last gate-accepted wheel update is not trusted:
    // dead-reckon from it with the wheel gyro's distance along its heading.
    Mat3 C_n_v = Mat3::Identity();
    factors::LevelVehicleFromAxle<double>(healthy_.C_n_b, config_.installation.C_w_b(),
                                          config_.installation.axle, &C_n_v);
    reacq_.p_wheel_before = healthy_.p_wheel + (odometer_ - healthy_.odometer) * C_n_v.col(0);
    reacq_.C_n_b_before = healthy_.C_n_b;
  }
  reacq_.velocity_known = finite && !divergence;
  reacq_.v_wheel_before = reacq_.velocity_known ? v : Vec3::Zero();
  reacq_.yaw_rate_before =
      reacq_.velocity_known && std::isfinite(axle_heading_rate_) ? axle_heading_rate_ : 0.0;
  front_.ClearWindows();
}

void WheelInsFilter::FinishReacquisition() {
  ImuSeries buffer;
  buffer.swap(reacq_.buffer);
  reacq_.active = false;
  if (buffer.empty()) return;
  if (reacq_.divergence) ekf_->ResetImuErrors(initial_errors_, initial_std_);
  ImuSeries corrected;
  corrected.reserve(buffer.size());
  for (const ImuSample& s : buffer) corrected.push_back(ekf_->errors().Correct(s));
  const WheelInstallation& inst = config_.installation;
  const Vec3 omega_ie_n = config_.mechanization.omega_ie_n();
  const double gap = buffer.front().t - reacq_.t_before;
  // The heading across the gap: the mean of the yaw rates before and after.
  const auto predicted = [&](double yaw_rate_after) {
    const double rate = reacq_.velocity_known ? 0.5 * (reacq_.yaw_rate_before + yaw_rate_after)
                                              : yaw_rate_after;
    return Mat3(Rz(rate * gap) * reacq_.C_n_b_before);
  };
  const double g = config_.mechanization.gravity;
  WheelAttitudeFix fix = ReacquireWheelAttitude(corrected, inst, predicted(reacq_.yaw_rate_before),
                                                omega_ie_n, g, options_.reacquisition);
  if (fix.ok) {
    fix = ReacquireWheelAttitude(corrected, inst, predicted(fix.yaw_rate), omega_ie_n, g,
                                 options_.reacquisition);
  }
  const Mat3 C_n_b = fix.ok ? fix.C_n_b : predicted(reacq_.yaw_rate_before);
  const double speed = fix.ok ? fix.speed : inst.WheelSpeed(corrected.front().gyro);
  Mat3 C_n_v = Mat3::Identity();
  factors::LevelVehicleFromAxle<double>(C_n_b, inst.C_w_b(), inst.axle, &C_n_v);
  const Vec3 v_wheel = speed * C_n_v.col(0);
  const Vec3 v_before = reacq_.velocity_known ? reacq_.v_wheel_before : v_wheel;
  const Vec3 p_wheel = reacq_.p_wheel_before + 0.5 * (v_before + v_wheel) * gap;
  NavState nav;
  nav.t = buffer.front().t;
  nav.q_n_b = Quat(C_n_b).normalized();
  const Vec3 w_nb_b = corrected.front().gyro - C_n_b.transpose() * omega_ie_n;
  nav.v_n = v_wheel - C_n_b * w_nb_b.cross(inst.lever_arm_b);
  nav.p_n = p_wheel - C_n_b * inst.lever_arm_b;

  // Open P (wheel_ins_filter.h, "gap"): position by an unknown vehicle
  // acceleration and the heading uncertainty over the gap, velocity by the
  // speed fit and the unseen road slope, attitude by the tilt of the fix and
  // the yaw rate change over the gap.
  const Covariance& P = ekf_->P();
  const double distance = 0.5 * (v_before.norm() + v_wheel.norm()) * gap;
  const double s_yaw = kReacqYawRateStd * gap;
  const double s_pos = 0.5 * kReacqAccelStd * gap * gap + distance * s_yaw;
  Mat3 P_pp = P.block<3, 3>(factors::kPos, factors::kPos);
  P_pp.diagonal().array() += s_pos * s_pos;
  const double s_h = kReacqSpeedStd + kReacqSpeedStdRelative * std::abs(speed);
  const double s_v = kReacqSpeedStd + std::abs(speed) * std::sin(options_.road_slope_std);
  const Vec3 var_v(s_h * s_h, s_h * s_h, s_v * s_v);
  const double yaw_var = (std::isfinite(P(factors::kAtt + 2, factors::kAtt + 2))
                              ? P(factors::kAtt + 2, factors::kAtt + 2) : 0.0) +
                         s_yaw * s_yaw +
                         (reacq_.divergence ? kDivergenceHeadingStd * kDivergenceHeadingStd : 0.0);
  const Vec3 var_att(kReacqTiltStd * kReacqTiltStd, kReacqTiltStd * kReacqTiltStd, yaw_var);
  if (!P_pp.allFinite()) P_pp = Mat3::Identity() * (s_pos * s_pos);
  const Mat3 C_before_pred = predicted(fix.yaw_rate);
  const double angle_change =
      LogSO3(Mat3(C_before_pred.transpose() * C_n_b)).dot(inst.axle_b());
  ekf_->ResetNavigation(nav, P_pp, var_v.asDiagonal(), var_att.asDiagonal());
  ++stats_.reacquisitions;
  stats_.events.push_back(
      {nav.t, RunEventKind::kReacquisition,
       std::string(reacq_.divergence ? "after a divergence"
                                     : "after a gap of " + Fixed(gap, kEventDecimals) + " s") +
           ", speed " + Fixed(speed, 3) + " m/s" +
           (fix.ok ? "" : ", too few samples: predicted attitude")});
  LOG(WARNING) << "t = " << nav.t << " s: re-acquired over " << buffer.back().t - nav.t << " s ("
               << buffer.size() << " samples" << (fix.ok ? "" : ", too few: predicted attitude")
               << "): speed " << speed << " m/s, wheel angle moved by " << angle_change * kRadToDeg
               << " deg against the prediction, specific-force fit rms " << fix.residual_rms
               << " m/s^2, " << (reacq_.divergence ? "after a divergence" : "after a gap of ")
               << (reacq_.divergence ? "" : std::to_string(gap) + " s");
  monitor_.Reset();
  stats_.wheel.consecutive_rejections = 0;
  front_.MarkClock(nav.t);
  ++stats_.imu_samples;
  stats_.last_time = nav.t;
  EndOfSample(nav.t);
  for (std::size_t i = 1; i < buffer.size(); ++i) Step(buffer[i], false);
}

}  // namespace ekf
}  // namespace wheelins
