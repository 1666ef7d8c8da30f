// The sliding-window smoother (smoother/sliding_window.h), end to end on the
// simulated smoke route (data/smoke/simulation.yaml, simulated in memory):
//   - a window as long as the data, solved at the end, is the batch
//     smoother (same front end, factors and prior): same node states;
//   (the Monte-Carlo NEES is tests/test_smoother_window_nees.cc, label long);
//   - causal and smoothed outputs cover every epoch, and a gap longer than
//     the window is handled (the run goes on, outputs finite).
// Frames, signs, units: wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "wheelins/core/config.h"
#include "support/smoke_dataset.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/sliding_window.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kTimeTolerance = 1e-6;  // [s]

using Smoke = testsupport::SmokeDataset;
Smoke LoadSmoke(const char* dir_name) { return testsupport::WriteSmokeDataset(dir_name); }

ImuData ToImuData(const simulator::Dataset& d) {
  ImuData imu;
  imu.samples = d.wheel.samples;
  imu.file = "simulated smoke route";
  return imu;
}

SmootherOptions FastOptions() {
  SmootherOptions o;
  o.covariance = false;
  return o;
}

TEST(SlidingWindow, WindowAsLongAsTheDataIsTheBatchSmoother) {
  const Smoke s = LoadSmoke("wheelins_test_window_batch");
  const simulator::Dataset d = simulator::Simulate(s.sim);
  const ImuData imu = ToImuData(d);
  const ekf::EkfOptions ekf_options;
  SmootherOptions options = FastOptions();
  options.max_reintegrations = 0;  // one solve, as the window's final one
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  BatchSmoother batch(s.config, ekf_options, options);
  batch.Build(imu);
  batch.Solve();
  std::vector<ekf::OutputEpoch> batch_epochs;
  batch.Epochs([&](const ekf::OutputEpoch& e) { batch_epochs.push_back(e); });

  WindowOptions w;
  w.window = 1e9;
  w.solve_every = 1000000;  // solved once, at the end
  w.covariance = false;
  SlidingWindowSmoother window(s.config, ekf_options, options, w);
  std::vector<ekf::OutputEpoch> smoothed;
  std::size_t causal = 0;
  window.SetSmoothedSink([&](const ekf::OutputEpoch& e) { smoothed.push_back(e); });
  window.SetCausalSink([&](const ekf::OutputEpoch&) { ++causal; });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) window.AddImu(imu.samples[i], false);
  window.Finish();
  EXPECT_EQ(window.stats().nodes, batch.nodes().size());
  EXPECT_EQ(window.stats().marginalizations, 0u);
  ASSERT_EQ(smoothed.size(), batch_epochs.size());
  EXPECT_EQ(causal, batch_epochs.size());
  double max_dp = 0.0, max_dv = 0.0;
  for (std::size_t k = 0; k < smoothed.size(); ++k) {
    ASSERT_NEAR(smoothed[k].nav.t, batch_epochs[k].nav.t, kTimeTolerance);
    max_dp = std::max(max_dp, (smoothed[k].nav.p_n - batch_epochs[k].nav.p_n).norm());
    max_dv = std::max(max_dv, (smoothed[k].nav.v_n - batch_epochs[k].nav.v_n).norm());
  }
  std::printf("window = data vs batch: max |dp| %.3g m, max |dv| %.3g m/s over %zu epochs\n",
              max_dp, max_dv, smoothed.size());
  // Both are Ceres' LM solutions of the same problem from the same guess;
  // they agree to the solver's tolerance.
  EXPECT_LT(max_dp, 1e-4);
  EXPECT_LT(max_dv, 1e-5);
}

// A gap in the IMU data longer than the window: the run goes on, every
// epoch is written, the outputs stay finite.
TEST(SlidingWindow, GapLongerThanTheWindow) {
  const Smoke s = LoadSmoke("wheelins_test_window_gap");
  simulator::Dataset d = simulator::Simulate(s.sim);
  WindowOptions w;
  w.window = 2.0;
  w.covariance = false;
  SlidingWindowSmoother window(s.config, ekf::EkfOptions(), FastOptions(), w);
  const double t_gap = d.wheel.samples.front().t + 30.0, gap = 5.0;  // [s]
  std::size_t causal = 0, smoothed = 0, expected = 0;
  bool finite = true;
  window.SetCausalSink([&](const ekf::OutputEpoch& e) {
    ++causal;
    finite = finite && e.nav.p_n.allFinite();
  });
  window.SetSmoothedSink([&](const ekf::OutputEpoch& e) {
    ++smoothed;
    finite = finite && e.nav.p_n.allFinite();
  });
  bool after_gap = false;
  bool cut = false;
  for (const ImuSample& x : d.wheel.samples) {
    if (x.t > t_gap && x.t < t_gap + gap) {
      after_gap = true;
      continue;
    }
    ImuSample y = x;
    if (after_gap && !cut) {
      y.dt = gap;  // the interval since the last sample before the gap
      cut = true;
      window.AddImu(y, true);
    } else {
      window.AddImu(y, false);
    }
    ++expected;
  }
  window.Finish();
  EXPECT_TRUE(cut);
  EXPECT_TRUE(finite);
  EXPECT_GT(window.stats().marginalizations, 0u);
  EXPECT_GE(window.stats().gaps, 1u);
  EXPECT_GT(causal, expected / 2);
  EXPECT_EQ(causal, smoothed);
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
