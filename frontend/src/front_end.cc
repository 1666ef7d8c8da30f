// The Wheel-INS front end; the design is in front_end.h.
#include "wheelins/frontend/front_end.h"

#include "wheelins/core/error.h"
#include "wheelins/factors/model_util.h"
#include "wheelins/factors/odo_nhc.h"
#include "wheelins/factors/wheel_measurement.h"
#include "wheelins/factors/wheel_nhc.h"
#include "wheelins/factors/zihr.h"
#include "wheelins/factors/zupt.h"

namespace wheelins {
namespace frontend {

FrontEnd::FrontEnd(const RunConfig& run, const FrontEndOptions& options)
    : run_(run),
      options_(options),
      speed_window_(run.speed_window),
      velocity_window_(run.speed_window),
      rate_window_(run.update_interval),
      detector_([&] {
        estimation::StationaryOptions s = options.stationary;
        s.vrw = run.imu_noise.vrw;
        return s;
      }()),
      scheduler_(run.update_interval, run.update_clock_anchor) {}

void FrontEnd::SetOdometer(const OdoSeries& odo) {
  if (odo.empty()) {
    throw InputError(run_.odometer_path, "", "the odometer record is empty (ODO/INS mode)");
  }
  odo_ = odo;
  odo_cursor_ = 0;
}

void FrontEnd::AddSource(std::shared_ptr<MeasurementSource> source) {
  sources_.push_back(std::move(source));
}

void FrontEnd::ClearWindows() {
  speed_window_.Clear();
  velocity_window_.Clear();
  rate_window_.Clear();
  detector_.Clear();
}

Vec3 FrontEnd::RestRate(const Estimate& e) const {
  return e.errors().bg + e.nav().C_n_b().transpose() * run_.mechanization.omega_ie_n();
}

bool FrontEnd::OdometerSpeed(double t, double* speed) const {
  if (odo_.empty() || t < odo_.front().t || t > odo_.back().t) return false;
  while (odo_cursor_ + 1 < odo_.size() && odo_[odo_cursor_ + 1].t < t) ++odo_cursor_;
  while (odo_cursor_ > 0 && odo_[odo_cursor_].t > t) --odo_cursor_;
  const OdoSample& a = odo_[odo_cursor_];
  if (odo_cursor_ + 1 >= odo_.size()) {
    *speed = a.speed;
    return true;
  }
  const OdoSample& b = odo_[odo_cursor_ + 1];
  const double w = (t - a.t) / (b.t - a.t);
  *speed = a.speed + w * (b.speed - a.speed);
  return true;
}

double FrontEnd::Speed(const Estimate& e) const {
  if (options_.mode == estimation::Mode::kOdoIns) {
    double s = 0.0;
    return OdometerSpeed(e.nav().t, &s) ? s : 0.0;
  }
  ImuSample avg;
  avg.gyro = speed_window_.Mean();
  return run_.installation.WheelSpeed(e.errors().Correct(avg).gyro);
}

bool FrontEnd::SpeedLagShift(const Estimate& e, Vec3* shift) const {
  Mat3 C_n_v;
  if (!factors::LevelVehicleFromAxle<double>(e.nav().C_n_b(), run_.installation.C_w_b(),
                                             run_.installation.axle, &C_n_v)) {
    return false;
  }
  *shift = Vec3((C_n_v.transpose() * (e.VehicleVelocity() - velocity_window_.Mean()))(
                    factors::WheelNhcModel::kRowSpeed),
                0.0, 0.0);
  return true;
}

void FrontEnd::Stationary(double t, UpdateEpoch* epoch) {
  epoch->stationary = true;
  if (options_.zupt) {
    factors::ZuptModel m;
    m.sigma = options_.zupt_std;
    epoch->measurements.push_back(MakeMeasurement(ZuptKind(), t, m));
  }
  if (options_.zihr && rate_window_.Span() > 0.0) {
    factors::ZihrRateModel m;
    m.gyro_raw_b = rate_window_.Mean();
    m.omega_ie_n = run_.mechanization.omega_ie_n();
    m.window = rate_window_.Span();
    m.arw = run_.imu_noise.arw;
    m.sigma_extra = options_.zihr_rate_std;
    epoch->measurements.push_back(MakeMeasurement(ZihrKind(), t, m));
  }
}

void FrontEnd::Moving(double t, const Estimate& estimate, UpdateEpoch* epoch) {
  if (options_.mode == estimation::Mode::kOdoIns) {
    factors::OdoNhcModel m;
    if (!OdometerSpeed(t, &m.speed)) return;  // outside the odometer record
    m.gyro_raw_b = speed_window_.Mean();
    m.omega_ie_n = run_.mechanization.omega_ie_n();
    m.body = run_.body;
    m.sigma_speed = run_.wheel_speed_std.x();
    m.sigma_lateral = run_.wheel_speed_std.y();
    m.sigma_vertical = run_.wheel_speed_std.z();
    epoch->measurements.push_back(MakeMeasurement(OdoNhcKind(), t, m));
    return;
  }
  const factors::WheelNhcModel m =
      factors::WheelMeasurement(speed_window_.Mean(), run_, options_.road_slope_std);
  Vec3 shift = Vec3::Zero();
  if (options_.speed_lag_compensation && velocity_window_.Full() &&
      !SpeedLagShift(estimate, &shift)) {
    epoch->wheel_degenerate = true;
    return;
  }
  epoch->wheel = true;
  epoch->measurements.push_back(MakeMeasurement(WheelNhcKind(), t, m, shift));
}

UpdateEpoch FrontEnd::Add(const ImuSample& raw, const Vec3& v_prev, const Estimate& estimate) {
  UpdateEpoch epoch;
  epoch.t = raw.t;
  speed_window_.Add(raw.t, raw.dt, raw.gyro);
  rate_window_.Add(raw.t, raw.dt, raw.gyro);
  // Mean predicted wheel-centre velocity over the sample's interval (trapezoid).
  velocity_window_.Add(raw.t, raw.dt, 0.5 * (v_prev + estimate.VehicleVelocity()));
  detector_.Add(raw);
  if (scheduler_.Due(raw.t)) {
    const double speed = Speed(estimate);
    detector_.SetRestRate(RestRate(estimate));
    const bool stationary = (options_.zupt || options_.zihr) && detector_.Stationary(speed);
    const bool made = stationary || options_.mode == estimation::Mode::kOdoIns ||
                      speed_window_.Full();
    if (made) {
      epoch.speed = speed;
      if (stationary) {
        Stationary(raw.t, &epoch);
      } else {
        Moving(raw.t, estimate, &epoch);
      }
      scheduler_.Mark(raw.t);
    }
  }
  for (const auto& source : sources_) source->Poll(raw, &epoch.measurements);
  return epoch;
}

}  // namespace frontend
}  // namespace wheelins
