// Stationary detector; see stationary_detector.h.
#include "wheelins/estimation/stationary_detector.h"

#include <algorithm>
#include <cmath>

namespace wheelins {
namespace estimation {
namespace {
constexpr int kResumEvery = 4096;
}  // namespace

void StationaryDetector::Add(const ImuSample& raw) {
  if (!options_.enabled || !(raw.dt > 0.0)) return;
  const double dt = raw.dt;
  items_.push_back(raw);
  span_ += dt;
  sum_w2_ += raw.gyro.squaredNorm() * dt;
  sum_w_ += raw.gyro * dt;
  sum_f_ += raw.accel * dt;
  sum_f2_ += raw.accel.cwiseAbs2() * dt;
  last_dt_ = dt;
  while (items_.size() > 1 && span_ - items_.front().dt >= options_.window - 0.5 * dt) {
    const ImuSample& s = items_.front();
    span_ -= s.dt;
    sum_w2_ -= s.gyro.squaredNorm() * s.dt;
    sum_w_ -= s.gyro * s.dt;
    sum_f_ -= s.accel * s.dt;
    sum_f2_ -= s.accel.cwiseAbs2() * s.dt;
    items_.pop_front();
  }
  if (++adds_since_resum_ >= kResumEvery) {
    adds_since_resum_ = 0;
    span_ = 0.0;
    sum_w2_ = 0.0;
    sum_w_.setZero();
    sum_f_.setZero();
    sum_f2_.setZero();
    for (const ImuSample& s : items_) {
      span_ += s.dt;
      sum_w2_ += s.gyro.squaredNorm() * s.dt;
      sum_w_ += s.gyro * s.dt;
      sum_f_ += s.accel * s.dt;
      sum_f2_ += s.accel.cwiseAbs2() * s.dt;
    }
  }
}

void StationaryDetector::Clear() {
  items_.clear();
  span_ = 0.0;
  sum_w2_ = 0.0;
  sum_w_.setZero();
  sum_f_.setZero();
  sum_f2_.setZero();
}

void StationaryDetector::SetRestStatistics(double gyro_rms, double accel_std) {
  rest_gyro_rms_ = std::isfinite(gyro_rms) ? std::max(0.0, gyro_rms) : 0.0;
  rest_accel_std_ = std::isfinite(accel_std) ? std::max(0.0, accel_std) : 0.0;
}

double StationaryDetector::GyroRms() const {
  if (!(span_ > 0.0)) return 0.0;
  const double ms =
      (sum_w2_ - 2.0 * rest_rate_.dot(sum_w_) + rest_rate_.squaredNorm() * span_) / span_;
  return std::sqrt(std::max(0.0, ms));
}

double StationaryDetector::GyroThreshold() const {
  return std::max(options_.gyro_rms_max, kRestFactor * rest_gyro_rms_);
}

double StationaryDetector::AccelThreshold() const {
  double accel_max = options_.accel_std_max;
  if (accel_max <= 0.0 && last_dt_ > 0.0) {
    accel_max = kAutoAccelSigmas * options_.vrw / std::sqrt(last_dt_) + kAutoAccelFloor;
  }
  return std::max(accel_max, kRestFactor * rest_accel_std_);
}

double StationaryDetector::AccelStdMax() const {
  if (!(span_ > 0.0)) return 0.0;
  const Vec3 mean = sum_f_ / span_;
  const Vec3 var = (sum_f2_ / span_ - mean.cwiseAbs2()).cwiseMax(0.0);
  return std::sqrt(var.maxCoeff());
}

bool StationaryDetector::Stationary(double speed) const {
  if (!options_.enabled || items_.empty()) return false;
  if (span_ < options_.window - 0.5 * last_dt_) return false;
  return GyroRms() < GyroThreshold() && AccelStdMax() < AccelThreshold() &&
         std::abs(speed) < options_.speed_max;
}

}  // namespace estimation
}  // namespace wheelins
