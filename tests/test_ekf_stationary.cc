// The stationary detector compares bias-corrected rates (issue 12, failure
// 5): a MEMS gyro bias of a few deg/s and an idling engine's vibration must
// not hide a stop, and a rolling wheel must still be seen as moving.
// Frames and signs: wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <random>

#include "wheelins/core/conventions.h"
#include "wheelins/core/rotation.h"
#include "wheelins/estimation/initialization.h"
#include "wheelins/estimation/stationary_detector.h"

namespace wheelins {
namespace ekf {
namespace {

constexpr double kDt = 1.0 / 120.0;

// A wheel IMU at rest for `rest` s, then rolling at `spin` rad/s about its
// x axle, with a gyro bias, white noise and vibration at rest.
ImuSeries Recording(const Vec3& bias, double rest, double roll, double spin, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr double kGyroNoise = 0.1 * kDegToRad;  // per sample
  constexpr double kVibration = 0.25;             // [m/s^2] per sample, at rest
  ImuSeries out;
  double alpha = 0.3;
  for (int k = 0; k * kDt <= rest + roll; ++k) {
    ImuSample s;
    s.t = 50.0 + k * kDt;
    s.dt = k == 0 ? 0.0 : kDt;
    const bool moving = k * kDt > rest;
    const double w = moving ? spin : 0.0;
    alpha += w * kDt;
    s.gyro = bias + Vec3(w, 0.0, 0.0);
    s.accel = -(Rx(alpha).transpose() * Vec3(0.0, 0.0, kDefaultGravity));
    for (int a = 0; a < 3; ++a) {
      s.gyro[a] += kGyroNoise * normal(rng);
      s.accel[a] += (moving ? 0.02 : kVibration) * normal(rng);
    }
    out.push_back(s);
  }
  return out;
}

const Vec3 kBias = Vec3(2.0, -3.0, 1.5) * kDegToRad;  // a DOT's few deg/s

// The static alignment over 6 s of rest with a 3 deg/s gyro bias and an
// idling engine's vibration uses the whole period (the detector compared
// the raw rates and cut it to the first window), and stops at the motion.
TEST(StationaryBiasCorrected, StaticAlignmentKeepsABiasedRest) {
  for (unsigned seed : {1u, 2u, 3u}) {
    RunConfig c;
    c.config_path = "run.yaml";
    c.installation.wheel_radius = 0.29;
    c.initial.vehicle_heading = 0.0;
    c.imu_noise.vrw = 0.1 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
    estimation::StationaryOptions d;
    d.vrw = c.imu_noise.vrw;
    c.initial.static_duration = 6.0;
    const ImuSeries data = Recording(kBias, 8.0, 5.0, -10.0, seed);
    const estimation::AlignmentResult a = estimation::InitialAlignment(c, estimation::Mode::kWheelImu, data, d);
    EXPECT_GT(a.static_used, 5.9) << seed;
    EXPECT_LT((a.errors.bg - kBias).norm(), 0.05 * kDegToRad) << seed;
    // A configured period that runs into the motion is still cut there.
    c.initial.static_duration = 11.0;
    const estimation::AlignmentResult cut = estimation::InitialAlignment(c, estimation::Mode::kWheelImu, data, d);
    EXPECT_LT(cut.static_used, 8.0 + 1e-6) << seed;
    EXPECT_GT(cut.static_used, 8.0 - 2.0 * d.window) << seed;
  }
}

// The detector about the rest rate: fires at rest with the bias removed and
// the vibration learned at rest, not while rolling, not on raw rates.
TEST(StationaryBiasCorrected, DetectorAboutTheRestRate) {
  estimation::StationaryOptions o;
  o.vrw = 0.1 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  const ImuSeries data = Recording(kBias, 6.0, 3.0, -10.0, 4);
  const estimation::RestPattern rest = estimation::FirstWindowRest(data, data.front().t, data.front().t + 6.0, o.window);
  ASSERT_TRUE(rest.at_rest);
  estimation::StationaryDetector raw(o), corrected(o);
  corrected.SetRestRate(rest.gyro_mean);
  corrected.SetRestStatistics(rest.gyro_rms, rest.accel_std);
  int raw_still = 0, corrected_still = 0, windows = 0;
  for (const ImuSample& s : data) {
    raw.Add(s);
    corrected.Add(s);
    if (s.t - data.front().t < o.window || s.t - data.front().t > 6.0) continue;
    ++windows;
    raw_still += raw.Stationary(0.0) ? 1 : 0;
    corrected_still += corrected.Stationary(0.0) ? 1 : 0;
  }
  EXPECT_EQ(raw_still, 0) << "raw rates with a 3.9 deg/s bias never look still";
  EXPECT_EQ(corrected_still, windows);
  EXPECT_FALSE(corrected.Stationary(0.0)) << "rolling at the end";
  EXPECT_GT(corrected.GyroRms(), 5.0);
  // A first window that rolls is not a rest pattern.
  const ImuSeries rolling = Recording(kBias, 0.0, 3.0, -10.0, 5);
  EXPECT_FALSE(estimation::FirstWindowRest(rolling, rolling.front().t, rolling.back().t, o.window).at_rest);
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
