// Smoke motion; the equations are in smoke_motion.h.
#include "smoke_motion.h"
#include "gauss_legendre.h"

#include <algorithm>
#include <cmath>

namespace wheelins {
namespace test {
namespace {

// Smooth step of duration T started at tau = 0 (smoke_motion.h):
// value g, its time derivatives and its time integral.
struct Step {
  double value = 0.0, rate = 0.0, acc = 0.0, integral = 0.0;
};
Step SmoothStep(double tau, double T) {
  Step s;
  if (tau <= 0.0) return s;
  if (tau >= T) {
    s.value = 1.0;
    s.integral = tau - 0.5 * T;
    return s;
  }
  const double x = tau / T;
  const double a = 2.0 * kPi * x;
  s.value = x - std::sin(a) / (2.0 * kPi);
  s.rate = (1.0 - std::cos(a)) / T;
  s.acc = 2.0 * kPi * std::sin(a) / (T * T);
  s.integral = T * (0.5 * x * x + (std::cos(a) - 1.0) / (4.0 * kPi * kPi));
  return s;
}

// Spacing of the stored positions [s].
constexpr double kKnotStep = 0.05;

}  // namespace

SmokePath::SmokePath(const SmokeProfile& profile) : profile_(profile), knot_step_(kKnotStep) {
  const int n = static_cast<int>(std::ceil(profile_.duration / knot_step_)) + 1;
  knot_p_n_.resize(n + 1);
  knot_p_n_[0] = profile_.start_n;
  for (int j = 1; j <= n; ++j)
    knot_p_n_[j] = knot_p_n_[j - 1] + IntegrateVelocity((j - 1) * knot_step_, j * knot_step_);
}

PlanarState SmokePath::Profile(double t) const {
  const SmokeProfile& p = profile_;
  const Step up = SmoothStep(t - p.accel_start, p.accel_duration);
  const Step down = SmoothStep(t - p.decel_start, p.decel_duration);
  const Step turn = SmoothStep(t - p.turn_start, p.turn_duration);
  PlanarState s;
  s.speed = p.cruise_speed * (up.value - down.value);
  s.accel = p.cruise_speed * (up.rate - down.rate);
  s.distance = p.cruise_speed * (up.integral - down.integral);
  s.psi = p.initial_heading + p.turn_angle * turn.value;
  s.psi_rate = p.turn_angle * turn.rate;
  s.psi_acc = p.turn_angle * turn.acc;
  return s;
}

Vec3 SmokePath::IntegrateVelocity(double t0, double t1) const {
  const double mid = 0.5 * (t0 + t1), half = 0.5 * (t1 - t0);
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < kGaussNodes; ++i) sum += kGaussW[i] * Velocity(mid + half * kGaussX[i]);
  return half * sum;
}

PlanarState SmokePath::At(double t) const {
  PlanarState s = Profile(t);
  const int last = static_cast<int>(knot_p_n_.size()) - 1;
  const int j = std::clamp(static_cast<int>(std::floor(t / knot_step_)), 0, last);
  s.p_n = knot_p_n_[j] + IntegrateVelocity(j * knot_step_, t);
  return s;
}

SmokeDataset MakeSmokeDataset(const SmokeOptions& options) {
  SmokeDataset d;
  d.options = options;
  auto path = std::make_shared<const SmokePath>(options.profile);
  auto motion = std::make_shared<const WheelImuMotion>(path, options.installation,
                                                       options.initial_wheel_angle);
  d.motion = motion;
  d.imu = SynthesizeImu(*motion, 0.0, options.profile.duration, options.rate, options.env);
  d.truth.reserve(d.imu.size());
  d.states.reserve(d.imu.size());
  for (const ImuSample& s : d.imu) {
    d.truth.push_back(motion->Truth(s.t));
    d.states.push_back(TruthState(*motion, s.t));
  }
  return d;
}

}  // namespace test
}  // namespace wheelins
