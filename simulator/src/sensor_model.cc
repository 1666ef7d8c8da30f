// Sensor error models; the math is in sensor_model.h.
#include "wheelins/simulator/sensor_model.h"

#include <cmath>

namespace wheelins::simulator {

namespace {
// Stream offsets inside one triad's block of random streams.
enum TriadStream : std::uint64_t {
  kStreamBiasTurnOn = 0,
  kStreamScaleTurnOn = 1,
  kStreamNonOrth = 2,
  kStreamBiasGm = 3,
  kStreamScaleGm = 4,
  kStreamWhite = 5,
  kStreamsPerTriad = 8,
};
constexpr std::uint64_t kGyroBlock = 0;
constexpr std::uint64_t kAccelBlock = 1;
constexpr std::uint64_t kStreamsPerImu = 2 * kStreamsPerTriad;
}  // namespace

ImuErrorSpec ImuErrorSpec::Mems() {
  // ICM-20602 (paper Table 1): bias 200 deg/h, ARW 0.24 deg/sqrt(h),
  // accel bias 0.01 m/s^2, VRW 3 m/s/sqrt(h). Drift, scale factor and
  // non-orthogonality: typical consumer-MEMS values.
  ImuErrorSpec s;
  s.gyro.bias_turn_on = 200.0 * kDegPerHourToRadPerSec;
  s.gyro.bias_gm_std = 20.0 * kDegPerHourToRadPerSec;
  s.gyro.bias_corr_time = kSecondsPerHour;
  s.gyro.scale_turn_on = 1000.0 * kPpm;
  s.gyro.scale_gm_std = 100.0 * kPpm;
  s.gyro.scale_corr_time = kSecondsPerHour;
  s.gyro.nonorthogonality = 0.05 * kDegToRad;
  s.gyro.white_noise = 0.24 * kDegPerSqrtHourToRadPerSqrtSec;
  s.accel.bias_turn_on = 0.01;
  s.accel.bias_gm_std = 0.001;
  s.accel.bias_corr_time = kSecondsPerHour;
  s.accel.scale_turn_on = 1000.0 * kPpm;
  s.accel.scale_gm_std = 100.0 * kPpm;
  s.accel.scale_corr_time = kSecondsPerHour;
  s.accel.nonorthogonality = 0.05 * kDegToRad;
  s.accel.white_noise = 3.0 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  return s;
}

ImuErrorSpec ImuErrorSpec::Tactical() {
  // POS320 (paper Table 1): bias 0.5 deg/h, ARW 0.05 deg/sqrt(h), accel bias
  // 0.00025 m/s^2, VRW 0.1 m/s/sqrt(h). Drift, scale, non-orthogonality:
  // typical tactical-grade values.
  ImuErrorSpec s;
  s.gyro.bias_turn_on = 0.5 * kDegPerHourToRadPerSec;
  s.gyro.bias_gm_std = 0.05 * kDegPerHourToRadPerSec;
  s.gyro.bias_corr_time = kSecondsPerHour;
  s.gyro.scale_turn_on = 50.0 * kPpm;
  s.gyro.scale_gm_std = 5.0 * kPpm;
  s.gyro.scale_corr_time = kSecondsPerHour;
  s.gyro.nonorthogonality = 0.005 * kDegToRad;
  s.gyro.white_noise = 0.05 * kDegPerSqrtHourToRadPerSqrtSec;
  s.accel.bias_turn_on = 0.00025;
  s.accel.bias_gm_std = 0.000025;
  s.accel.bias_corr_time = kSecondsPerHour;
  s.accel.scale_turn_on = 50.0 * kPpm;
  s.accel.scale_gm_std = 5.0 * kPpm;
  s.accel.scale_corr_time = kSecondsPerHour;
  s.accel.nonorthogonality = 0.005 * kDegToRad;
  s.accel.white_noise = 0.1 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  return s;
}

TriadErrorModel::TriadErrorModel(const TriadErrorSpec& spec, std::uint64_t seed,
                                 std::uint64_t stream)
    : spec_(spec),
      rng_bias_gm_(seed, stream + kStreamBiasGm),
      rng_scale_gm_(seed, stream + kStreamScaleGm),
      rng_white_(seed, stream + kStreamWhite) {
  Rng rng_bias0(seed, stream + kStreamBiasTurnOn);
  Rng rng_scale0(seed, stream + kStreamScaleTurnOn);
  Rng rng_nonorth(seed, stream + kStreamNonOrth);
  // The draws are made even when the value is given: the other errors of
  // the seed stay the same.
  bias0_ = GaussianVec3(&rng_bias0, spec_.bias_turn_on);
  if (spec_.bias_turn_on_value) bias0_ = *spec_.bias_turn_on_value;
  scale0_ = GaussianVec3(&rng_scale0, spec_.scale_turn_on);
  if (spec_.scale_turn_on_value) scale0_ = *spec_.scale_turn_on_value;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double x = rng_nonorth.Gaussian(spec_.nonorthogonality);
      if (r != c) current_.nonorthogonality(r, c) = x;
    }
  }
  if (spec_.nonorthogonality_value) current_.nonorthogonality = *spec_.nonorthogonality_value;
  if (!spec_.terms.nonorthogonality) current_.nonorthogonality.setZero();
  if (!spec_.terms.bias_turn_on) bias0_.setZero();
  if (!spec_.terms.scale_turn_on) scale0_.setZero();
  bias_gm_ = GaussianVec3(&rng_bias_gm_, spec_.bias_gm_std);
  scale_gm_ = GaussianVec3(&rng_scale_gm_, spec_.scale_gm_std);
  UpdateCurrent();
}

void TriadErrorModel::UpdateCurrent() {
  current_.bias = bias0_ + (spec_.terms.bias_drift ? bias_gm_ : Vec3::Zero());
  current_.scale = scale0_ + (spec_.terms.scale_drift ? scale_gm_ : Vec3::Zero());
}

Vec3 TriadErrorModel::Apply(const Vec3& truth, double dt, bool first) {
  if (!first && dt > 0.0) {
    AdvanceGaussMarkov(&bias_gm_, spec_.bias_gm_std, spec_.bias_corr_time, dt, &rng_bias_gm_);
    AdvanceGaussMarkov(&scale_gm_, spec_.scale_gm_std, spec_.scale_corr_time, dt, &rng_scale_gm_);
    UpdateCurrent();
  }
  Vec3 out = truth + current_.scale.cwiseProduct(truth) + current_.nonorthogonality * truth +
             current_.bias;
  if (spec_.white_noise > 0.0 && dt > 0.0) {
    const Vec3 w = GaussianVec3(&rng_white_, spec_.white_noise / std::sqrt(dt));
    if (spec_.terms.white_noise) out += w;
  }
  return out;
}

ImuErrorModel::ImuErrorModel(const ImuErrorSpec& spec, std::uint64_t seed, std::uint64_t stream)
    : gyro_(spec.gyro, seed, stream * kStreamsPerImu + kGyroBlock * kStreamsPerTriad),
      accel_(spec.accel, seed, stream * kStreamsPerImu + kAccelBlock * kStreamsPerTriad) {}

ImuSample ImuErrorModel::Apply(const ImuSample& truth) {
  ImuSample out = truth;
  out.gyro = gyro_.Apply(truth.gyro, truth.dt, first_);
  out.accel = accel_.Apply(truth.accel, truth.dt, first_);
  first_ = false;
  return out;
}

ImuErrors ImuErrorModel::current() const {
  ImuErrors e;
  e.bg = gyro_.current().bias;
  e.ba = accel_.current().bias;
  e.sg = gyro_.current().scale;
  e.sa = accel_.current().scale;
  return e;
}

OdometerErrorModel::OdometerErrorModel(const OdometerSpec& spec, std::uint64_t seed,
                                       std::uint64_t stream)
    : spec_(spec), rng_(seed, stream) {}

double OdometerErrorModel::Apply(double true_speed) {
  double out = (1.0 + spec_.scale) * true_speed;
  if (spec_.noise_std > 0.0) out += rng_.Gaussian(spec_.noise_std);
  return out;
}

}  // namespace wheelins::simulator
