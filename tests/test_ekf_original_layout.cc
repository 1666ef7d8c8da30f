// Issue 12, item 3: original-layout configs (i2Nav-WHU/Wheel-INS YAML).
// (a) A `starttime` that precedes the first sample must run, as the original
//     program does. The first sample of a record then has no known interval
//     (dt = 0); when the stationary check cuts the original's one-second
//     static period to its first sample (the data start in motion), the
//     alignment held "no IMU interval" and the run stopped. Here the smoke
//     route (data/smoke/simulation.yaml) is simulated without its static
//     start, written with its original-layout config, and read back with
//     starttime one second before the data and exactly at the first sample:
//     both must initialise, from the same alignment, and run without a
//     divergence (the data start in motion: the attitude and the speed are
//     re-acquired from the first window, wheel_ins_filter.cc Initialize).
// (b) The original program's shipped tuning (config/robot.yaml: arw 1.2,
//     vrw 6, gbstd 50, abstd 2000, gsstd 50, asstd 500) on a MEMS Wheel-IMU
//     whose axle gyro has a scale factor of 2000 ppm (2 sigma of the class,
//     40 x the tuning's gsstd): the wheel angle drifts by s omega_spin
//     (1.7 deg/s at 15 rad/s), which no state can absorb within its prior;
//     the innovations outgrow S and the chi-square gate locked the filter out
//     at the onset of motion (about 30 of 90 wheel updates rejected, a
//     divergence reported). The replay of issue 12 as far as the project can
//     make it: the smoke route with a left wheel, mounting pitch 2.5 deg and
//     heading -4.5 deg, lever arm [-0.015, 0.005, 0.005] m, Earth rate in the
//     gyros and turn-on gyro biases [-160, 15, 126] deg/h. With the
//     consistency inflation of P (wheel_ins_filter.h) the filter keeps lock.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/evaluation/score.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins {
namespace ekf {
namespace {

constexpr double kBeforeTheData = 1.0;  // [s] starttime this much before the first sample
constexpr double kMaxDistanceError = 0.05;  // of the driven distance (the estimate sums its wobble)

struct Moving {
  std::string original_config;
  double t_first = 0.0;
  double distance = 0.0;
};

const Moving& MovingFromTheStart() {
  static const Moving m = [] {
    Moving out;
    simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
        std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
    sim.speed.static_start = 0.0;  // moving from the first sample
    const std::string dir =
        (std::filesystem::temp_directory_path() / "wheelins_test_ekf_original_layout").string();
    const simulator::Dataset d = simulator::Simulate(sim);
    simulator::WriteDataset(sim, d, dir);
    out.original_config = dir + "/wheelins_original.yaml";
    out.t_first = d.wheel.samples.front().t;
    out.distance = d.distance;
    return out;
  }();
  return m;
}

struct Result {
  FilterStats stats;
};

Result RunWithStart(double start_time, const EkfOptions& options = EkfOptions()) {
  const Moving& m = MovingFromTheStart();
  RunConfig config = LoadRunConfig(m.original_config);
  EXPECT_TRUE(config.original_layout);
  config.imu.start_time = start_time;
  const ImuData imu = ReadImu(config.imu);
  WheelInsFilter filter(config, options);
  for (std::size_t i = 0; i < imu.samples.size(); ++i) {
    filter.AddImu(imu.samples[i], imu.AfterGap(i));
  }
  filter.Finish();
  return {filter.stats()};
}

TEST(EkfOriginalLayout, StartTimeBeforeTheFirstSampleRuns) {
  const Moving& m = MovingFromTheStart();
  Result before;
  ASSERT_NO_THROW(before = RunWithStart(m.t_first - kBeforeTheData));
  Result at;
  ASSERT_NO_THROW(at = RunWithStart(m.t_first));
  EXPECT_TRUE(before.stats.alignment.from_static);
  EXPECT_GE(before.stats.alignment.static_samples, 1u);
  EXPECT_GT(before.stats.alignment.static_used, 0.0);
  // The same alignment whether or not a record precedes the start.
  EXPECT_NEAR((before.stats.alignment.mean_accel - at.stats.alignment.mean_accel).norm(), 0.0,
              1e-9);
  EXPECT_FALSE(before.stats.Diverged());
  EXPECT_GT(before.stats.wheel.accepted, 0);
  EXPECT_NEAR(before.stats.distance, m.distance, kMaxDistanceError * m.distance);
}

// ekf.gap_reacquisition is about gaps: with it off, data that start in
// motion are still re-acquired from the first window (before: a one-sample
// "static alignment" of a spinning wheel, its spin taken for a gyro bias:
// here 16 divergences and 1540 m for 65 m; robot-track1 with starttime at
// the onset of motion diverged 2 s in, exit status 3).
TEST(EkfOriginalLayout, MovingStartIsReacquiredWithGapReacquisitionOff) {
  const Moving& m = MovingFromTheStart();
  EkfOptions options;
  options.gap_reacquisition = false;
  Result r;
  ASSERT_NO_THROW(r = RunWithStart(m.t_first, options));
  EXPECT_FALSE(r.stats.Diverged()) << r.stats.divergences.size() << " divergence(s), first at t = "
                                   << r.stats.divergences.front().t;
  EXPECT_GT(r.stats.wheel.accepted, 0);
  EXPECT_NEAR(r.stats.distance, m.distance, kMaxDistanceError * m.distance);
}

// The shipped tuning of the original program (config/robot.yaml).
ImuNoise ShippedTuning() {
  ImuNoise n;
  n.arw = 1.2 * kDegPerSqrtHourToRadPerSqrtSec;
  n.vrw = 6.0 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  n.gb_std = 50.0 * kDegPerHourToRadPerSec;
  n.ab_std = 2000.0 * kMilliGalToMPerSec2;
  n.gs_std = 50.0 * kPpm;
  n.as_std = 500.0 * kPpm;
  n.corr_time = kSecondsPerHour;
  return n;
}

constexpr double kAxleScale = -2000.0 * kPpm;  // 2 sigma of the MEMS class
// Bounds: the native-config EKF on this route keeps its horizontal RMS
// error well inside 1 % of the distance; a run that lost lock is off by
// tens of percent (the gyro's distance is right, the direction is not).
constexpr double kMaxHorizontalRmsFraction = 0.01;
constexpr double kMaxHeadingRmsDeg = 3.0;
constexpr int kMaxRejected = 3;  // of about 90 wheel updates

struct ShippedRun {
  FilterStats stats;
  evaluation::Scores scores;
  double distance = 0.0;
};

ShippedRun RunShippedTuning(const EkfOptions& options) {
  static const std::pair<std::string, simulator::Dataset> data = [] {
    simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
        std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
    sim.wheel_side = simulator::WheelSide::kLeft;
    sim.wheel.mount_pitch = 2.5 * kDegToRad;
    sim.wheel.mount_heading = -4.5 * kDegToRad;
    sim.wheel.lever_arm_b = Vec3(-0.015, 0.005, 0.005);
    sim.earth_rotation = true;
    sim.wheel_errors.gyro.bias_turn_on_value = Vec3(-160.0, 15.0, 126.0) * kDegPerHourToRadPerSec;
    sim.wheel_errors.gyro.scale_turn_on_value = Vec3(kAxleScale, 0.0, 0.0);
    const std::string dir =
        (std::filesystem::temp_directory_path() / "wheelins_test_ekf_shipped_tuning").string();
    simulator::Dataset d = simulator::Simulate(sim);
    simulator::WriteDataset(sim, d, dir);
    return std::make_pair(dir + "/wheelins_original.yaml", std::move(d));
  }();
  RunConfig config = LoadRunConfig(data.first);
  EXPECT_TRUE(config.original_layout);
  config.imu_noise = ShippedTuning();
  const ImuData imu = ReadImu(config.imu);
  WheelInsFilter filter(config, options);
  Trajectory vehicle;
  filter.SetEpochCallback([&vehicle](const WheelInsFilter& f) { vehicle.push_back(f.Vehicle()); });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) filter.AddImu(imu.samples[i], imu.AfterGap(i));
  filter.Finish();
  ShippedRun out;
  out.stats = filter.stats();
  out.scores = evaluation::Score(vehicle, data.second.wheel.truth, evaluation::ScoreOptions());
  out.distance = data.second.distance;
  return out;
}

TEST(EkfOriginalLayout, ShippedTuningKeepsLockWithAnAxleScaleFarAboveItsStd) {
  const ShippedRun run = RunShippedTuning(EkfOptions());
  EkfOptions without;
  without.inflation_after_rejections = 0;
  const ShippedRun before = RunShippedTuning(without);
  std::printf("shipped tuning, axle scale %.0f ppm: wheel updates %lld rejected / %lld attempted, "
              "%lld inflated (max x%.1f), %zu divergence(s), horizontal RMS %.3f m (%.2f %% of "
              "%.1f m), heading RMS %.2f deg; without the inflation: %lld rejected, %lld forced, "
              "%zu divergence(s), horizontal RMS %.3f m, heading RMS %.2f deg\n",
              kAxleScale / kPpm, static_cast<long long>(run.stats.wheel.rejected),
              static_cast<long long>(run.stats.wheel.attempted),
              static_cast<long long>(run.stats.wheel.inflated), run.stats.wheel.max_inflation,
              run.stats.divergences.size(), run.scores.horizontal.rms,
              100.0 * run.scores.horizontal.rms / run.distance, run.distance,
              run.scores.heading.rms * kRadToDeg, static_cast<long long>(before.stats.wheel.rejected),
              static_cast<long long>(before.stats.wheel.forced), before.stats.divergences.size(),
              before.scores.horizontal.rms, before.scores.heading.rms * kRadToDeg);
  // The failure this reproduces: without the inflation the gate locks the
  // filter out.
  EXPECT_TRUE(before.stats.Diverged() || before.stats.wheel.rejected > 10 * kMaxRejected);
  // With it: lock kept, no divergence, the trajectory as good as a native run's.
  EXPECT_FALSE(run.stats.Diverged());
  EXPECT_LE(run.stats.wheel.rejected, kMaxRejected);
  EXPECT_GT(run.stats.wheel.inflated, 0);
  EXPECT_LT(run.scores.horizontal.rms, kMaxHorizontalRmsFraction * run.distance);
  EXPECT_LT(run.scores.heading.rms * kRadToDeg, kMaxHeadingRmsDeg);
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
