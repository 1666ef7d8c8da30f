// Time-window averaging; see window_average.h.
#include "wheelins/frontend/window_average.h"

namespace wheelins {
namespace frontend {
namespace {
// The running sums are recomputed from the items now and then so that
// rounding does not accumulate over a long run.
constexpr int kResumEvery = 4096;
}  // namespace

void WindowAverage::Add(double t, double dt, const Vec3& x) {
  if (!(dt > 0.0)) return;
  items_.push_back({t, dt, x});
  sum_ += x * dt;
  span_ += dt;
  last_dt_ = dt;
  // Keep the samples whose interval ends after t - window, i.e. drop the
  // oldest while the remaining ones still cover the window; the newest
  // sample always stays (a window shorter than one interval is that sample).
  while (items_.size() > 1 && span_ - items_.front().dt >= window_ - 0.5 * dt) {
    sum_ -= items_.front().x * items_.front().dt;
    span_ -= items_.front().dt;
    items_.pop_front();
  }
  if (++adds_since_resum_ >= kResumEvery) {
    adds_since_resum_ = 0;
    sum_.setZero();
    span_ = 0.0;
    for (const Item& it : items_) {
      sum_ += it.x * it.dt;
      span_ += it.dt;
    }
  }
}

void WindowAverage::Clear() {
  items_.clear();
  sum_.setZero();
  span_ = 0.0;
}

bool WindowAverage::Full() const {
  return !items_.empty() && span_ >= window_ - 0.5 * last_dt_;
}

Vec3 WindowAverage::Mean() const {
  if (!(span_ > 0.0)) return Vec3::Zero();
  return sum_ / span_;
}

}  // namespace frontend
}  // namespace wheelins
