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
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/wheel_ins_filter.h"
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

Result RunWithStart(double start_time) {
  const Moving& m = MovingFromTheStart();
  RunConfig config = LoadRunConfig(m.original_config);
  EXPECT_TRUE(config.original_layout);
  config.imu.start_time = start_time;
  const ImuData imu = ReadImu(config.imu);
  WheelInsFilter filter(config, EkfOptions());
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

}  // namespace
}  // namespace ekf
}  // namespace wheelins
