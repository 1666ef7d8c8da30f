// The replayed navigator of the batch's own decisions (replay_navigator.h).
#include "replay_navigator.h"

#include <cmath>

namespace wheelins {
namespace smoother {
namespace {
constexpr double kReplayTimeTolerance = 1e-9;  // [s] replayed epochs are the IMU timestamps
}  // namespace

void ReplayedTrajectory::Add(const estimation::OutputEpoch& e) {
  if (errors.empty() || !(errors.back().bg == e.errors.bg && errors.back().ba == e.errors.ba &&
                          errors.back().sg == e.errors.sg && errors.back().sa == e.errors.sa)) {
    errors.push_back(e.errors);
  }
  nav.push_back(e.nav);
  vehicle_v_n.push_back(e.vehicle.v_n);
  errors_index.push_back(static_cast<std::uint32_t>(errors.size() - 1));
}

ReplayNavigator::ReplayNavigator(const RunConfig& run, const Identity& identity,
                                 std::shared_ptr<const ReplayedTrajectory> trajectory,
                                 const frontend::NavigationStats& stats)
    : run_(run),
      identity_(identity),
      trajectory_(std::move(trajectory)),
      stats_(stats),
      front_(run, identity.front_end) {}

void ReplayNavigator::AddImu(const ImuSample& raw_in, bool after_gap) {
  const ReplayedTrajectory& tr = *trajectory_;
  if (next_ >= tr.nav.size() || raw_in.t < tr.nav[next_].t - kReplayTimeTolerance) {
    return;  // before the initialisation (or after the replayed end)
  }
  ImuSample raw = raw_in;
  raw.gyro += identity_.raw_gyro_offset;
  const Vec3 v_prev = current_.vehicle_v_n_;
  current_.nav_ = tr.nav[next_];
  current_.errors_ = tr.errors[tr.errors_index[next_]];
  current_.vehicle_v_n_ = tr.vehicle_v_n[next_];
  const ReplayedTrajectory::Prior* prior = tr.PriorAt(raw.t);
  const bool first = next_ == 0;
  ++next_;
  if (first) {
    front_.Start(raw.t);
    const estimation::AlignmentResult& a = stats_.alignment;
    if (a.from_static) front_.SetRestStatistics(a.rest_gyro_rms, a.rest_accel_std);
  } else if (after_gap) {
    front_.ClearWindows();
    front_.MarkClock(raw.t);
  } else {
    frontend::UpdateEpoch epoch = front_.Add(raw, v_prev, current_);
    for (auto& m : epoch.measurements) {
      if (measurement_cb_) measurement_cb_({std::move(m), true});
    }
  }
  // At a prior's epoch the graph takes its state (the prior's mean and the
  // node's initial guess) from the first pass's navigator; the front end was
  // asked about the replayed one.
  if (prior != nullptr) {
    current_.nav_ = prior->nav;
    current_.errors_ = prior->errors;
  }
  if (epoch_cb_) epoch_cb_(*this);
}

const ReplayedTrajectory::Prior* ReplayedTrajectory::PriorAt(double t) const {
  for (const Prior& p : priors) {
    if (std::abs(p.t - t) <= kReplayTimeTolerance) return &p;
  }
  return nullptr;
}

frontend::ErrorCovariance ReplayNavigator::Covariance() const {
  const ReplayedTrajectory::Prior* p = trajectory_->PriorAt(current_.nav_.t);
  return p != nullptr ? p->P : frontend::ErrorCovariance::Zero();
}

}  // namespace smoother
}  // namespace wheelins
