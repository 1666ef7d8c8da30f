// The several-IMU sliding window (smoother/vehicle_window.h; docs/vehicle.md
// "The sliding window") on the smoke route driven by a vehicle with a MEMS
// wheel IMU in each rear wheel (tests/data/vehicle_two_rear_wheels.yaml,
// simulated here and written as the dataset writer does). Each wheel's
// causal vehicle trajectory is scored against its own truth (drift at 20 m
// increments: the route is 68 m).
//  - the fused window's drift MEAN and vehicle heading RMS of each wheel are
//    below the mean of the two single-wheel windows' (the same window on
//    each wheel's own config);
//  - a window as long as the data, solved once at the end, is the vehicle
//    batch (same chains, ties, track width and radius scale blocks): same
//    smoothed states to the solvers' tolerance;
//  - with a short window every marginalization prior keeps the ties: it is
//    over the other chain's nodes and the track width too;
//  - the same input gives the same output files (bit for bit).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "support/two_rear_wheels.h"
#include "wheelins/core/config.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/ekf/navigator.h"
#include "wheelins/evaluation/score.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/smoother/sliding_window.h"
#include "wheelins/smoother/vehicle_batch.h"
#include "wheelins/smoother/vehicle_window.h"

namespace wheelins::smoother {
namespace {

constexpr double kDriftIncrement = 20.0;  // [m] (a 68 m route)
constexpr double kTimeTolerance = 1e-6;   // [s]

using TwoWheels = test::TwoRearWheels;
const TwoWheels& Data() {
  static const TwoWheels instance("vehicle_window");
  return instance;
}

std::vector<VehicleChainSpec> Chains(const TwoWheels& x) {
  std::vector<VehicleChainSpec> chains;
  for (const simulator::WheelImuSpec& w : x.config.wheel_imus) {
    VehicleChainSpec c;
    c.name = w.name;
    c.run = LoadRunConfig(x.dir + "/" + w.name + "/wheel_imu.yaml");
    ekf::EkfOptions options;
    options.mode = ekf::ResolveMode(options, c.run);
    options.mode_auto = false;
    c.navigator = frontend::NavigatorFactory(options);
    c.p_v_wheel = w.position_v;
    c.steered = w.steered;
    chains.push_back(std::move(c));
  }
  return chains;
}

WindowOptions FastWindow() {
  WindowOptions w;
  w.covariance = false;
  return w;
}

evaluation::Scores ScoreOf(const Trajectory& vehicle, const TruthSeries& truth) {
  evaluation::ScoreOptions options;
  options.drift_increment = kDriftIncrement;
  return evaluation::Score(vehicle, truth, options);
}

// The single window on one chain's own config: its causal wheel centre.
Trajectory SingleWindow(const VehicleChainSpec& chain, const WindowOptions& w) {
  SlidingWindowSmoother window(chain.run, chain.navigator, SmootherOptions(), w);
  Trajectory vehicle;
  window.SetCausalSink([&](const estimation::OutputEpoch& e) { vehicle.push_back(e.vehicle); });
  const ImuData imu = ReadImu(chain.run.imu);
  for (std::size_t i = 0; i < imu.samples.size(); ++i) window.AddImu(imu.samples[i], imu.AfterGap(i));
  window.Finish();
  return vehicle;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(VehicleWindow, FusedTwoRearWheelsBeatTheMeanOfTheSingleWindows) {
  const TwoWheels& x = Data();
  const std::vector<VehicleChainSpec> chains = Chains(x);
  ASSERT_EQ(chains.size(), 2u);
  const std::string out = x.dir + "/fused";
  const VehicleRunResult fused =
      RunVehicleWindow(chains, SmootherOptions(), FastWindow(), RigidTieOptions(), out);
  ASSERT_EQ(fused.chains.size(), 2u);
  double single_drift = 0.0, single_heading = 0.0;
  std::vector<evaluation::Scores> scores;
  for (std::size_t i = 0; i < chains.size(); ++i) {
    const TruthSeries& truth = x.dataset.wheels[i].truth;
    const evaluation::Scores single = ScoreOf(SingleWindow(chains[i], FastWindow()), truth);
    single_drift += 0.5 * single.drift.mean;
    single_heading += 0.5 * single.heading.rms;
    scores.push_back(ScoreOf(fused.chains[i].vehicle, truth));
    std::printf("%s: single window drift MEAN %.3f %%, heading RMS %.3f deg; fused %.3f %%, %.3f deg\n",
                chains[i].name.c_str(), 100.0 * single.drift.mean, single.heading.rms * kRadToDeg,
                100.0 * scores.back().drift.mean, scores.back().heading.rms * kRadToDeg);
    for (const std::string f : {"/traj.txt", "/vehicle.txt", "/std.txt", "/traj_smoothed.txt",
                                "/vehicle_smoothed.txt"}) {
      EXPECT_TRUE(std::filesystem::exists(out + "/" + chains[i].name + f)) << f;
    }
    EXPECT_FALSE(fused.chains[i].vehicle_smoothed.empty());
  }
  for (std::size_t i = 0; i < chains.size(); ++i) {
    EXPECT_LT(scores[i].drift.mean, single_drift) << chains[i].name;
    EXPECT_LT(scores[i].heading.rms, single_heading) << chains[i].name;
  }
  EXPECT_NE(fused.summary.find("rigid axle rear_left - rear_right"), std::string::npos)
      << fused.summary;
}

TEST(VehicleWindow, WindowAsLongAsTheDataIsTheVehicleBatch) {
  const TwoWheels& x = Data();
  const std::vector<VehicleChainSpec> chains = Chains(x);
  SmootherOptions options;
  options.covariance = false;
  options.max_reintegrations = 0;  // one solve, as the window's final one
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  const RigidTieOptions ties;
  VehicleBatch batch(chains, options, ties);
  std::vector<ImuData> imu;
  std::vector<const ImuData*> views;
  for (const VehicleChainSpec& c : chains) imu.push_back(ReadImu(c.run.imu));
  for (const ImuData& d : imu) views.push_back(&d);
  batch.Build(views);
  batch.Solve();

  WindowOptions w = FastWindow();
  w.window = 1e9;
  w.solve_every = 1000000;  // solved once, at the end
  VehicleWindow window(chains, options, w, ties);
  std::vector<std::vector<estimation::OutputEpoch>> smoothed(chains.size());
  std::vector<VehicleWindow::SampleSource> sources;
  std::vector<std::size_t> next(chains.size(), 0);
  for (std::size_t i = 0; i < chains.size(); ++i) {
    window.chain(i).SetSmoothedSink(
        [&smoothed, i](const estimation::OutputEpoch& e) { smoothed[i].push_back(e); });
    sources.push_back([&imu, &next, i](ImuSample* s, bool* gap) {
      if (next[i] >= imu[i].samples.size()) return false;
      *s = imu[i].samples[next[i]];
      *gap = imu[i].AfterGap(next[i]);
      ++next[i];
      return true;
    });
  }
  window.Run(sources);
  ASSERT_EQ(window.ties().size(), 1u);
  ASSERT_EQ(batch.ties().size(), 1u);
  EXPECT_EQ(window.ties()[0].ties, batch.ties()[0].ties);
  EXPECT_EQ(window.ties()[0].untied, batch.ties()[0].untied);
  EXPECT_GT(window.ties()[0].ties, 100u);
  EXPECT_EQ(window.prior_counts().priors, 0u);
  EXPECT_NEAR(*window.ties()[0].estimated_track, *batch.ties()[0].estimated_track, 1e-6);
  EXPECT_NEAR(window.radius_scale(1), batch.radius_scale(1), 1e-7);
  for (std::size_t i = 0; i < chains.size(); ++i) {
    std::vector<estimation::OutputEpoch> b;
    batch.chain(i).Epochs([&](const estimation::OutputEpoch& e) { b.push_back(e); });
    ASSERT_EQ(smoothed[i].size(), b.size());
    EXPECT_EQ(window.chain(i).stats().nodes, batch.chain(i).nodes().size());
    double max_dp = 0.0, max_dv = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      ASSERT_NEAR(smoothed[i][k].nav.t, b[k].nav.t, kTimeTolerance);
      max_dp = std::max(max_dp, (smoothed[i][k].nav.p_n - b[k].nav.p_n).norm());
      max_dv = std::max(max_dv, (smoothed[i][k].nav.v_n - b[k].nav.v_n).norm());
    }
    std::printf("%s: window = data vs vehicle batch: max |dp| %.3g m, max |dv| %.3g m/s\n",
                chains[i].name.c_str(), max_dp, max_dv);
    EXPECT_LT(max_dp, 1e-4);
    EXPECT_LT(max_dv, 1e-5);
  }
}

TEST(VehicleWindow, MarginalizedPriorsKeepTheTiesAndTheRunIsDeterministic) {
  const TwoWheels& x = Data();
  const std::vector<VehicleChainSpec> chains = Chains(x);
  WindowOptions w = FastWindow();
  w.window = 1.0;
  w.covariance = true;
  std::vector<std::string> outs;
  for (const std::string run : {"a", "b"}) {
    outs.push_back(x.dir + "/determinism_" + run);
    const VehicleRunResult r =
        RunVehicleWindow(chains, SmootherOptions(), w, RigidTieOptions(), outs.back());
    std::printf("%s", r.summary.c_str());
  }
  VehicleWindow v(chains, SmootherOptions(), w, RigidTieOptions());
  std::vector<ImuData> imu;
  for (const VehicleChainSpec& c : chains) imu.push_back(ReadImu(c.run.imu));
  std::vector<std::size_t> next(chains.size(), 0);
  std::vector<VehicleWindow::SampleSource> sources;
  for (std::size_t i = 0; i < chains.size(); ++i) {
    sources.push_back([&imu, &next, i](ImuSample* s, bool* gap) {
      if (next[i] >= imu[i].samples.size()) return false;
      *s = imu[i].samples[next[i]];
      *gap = imu[i].AfterGap(next[i]);
      ++next[i];
      return true;
    });
  }
  v.Run(sources);
  const VehicleWindow::PriorCounts& pc = v.prior_counts();
  std::printf("priors %zu, over both chains %zu, over the track width %zu\n", pc.priors,
              pc.cross_chain, pc.track_width);
  // The front ends replay their static start one chain after the other (the
  // first chain's start nodes have left a 1 s window before the second's
  // exist): those nodes leave untied; every other prior spans both chains.
  std::size_t start_nodes = 0;
  for (const VehicleChainSpec& c : chains) {
    start_nodes += static_cast<std::size_t>(
        std::lround(c.run.initial.static_duration / c.run.update_interval));
  }
  EXPECT_GT(pc.priors, 5 * start_nodes);
  EXPECT_GE(pc.cross_chain + start_nodes, pc.priors);
  EXPECT_EQ(pc.track_width, pc.cross_chain);
  for (const VehicleChainSpec& c : chains) {
    for (const std::string f : {"/traj.txt", "/std.txt", "/imuerror.txt", "/traj_smoothed.txt"}) {
      const std::string a = ReadAll(outs[0] + "/" + c.name + f);
      EXPECT_FALSE(a.empty()) << c.name << f;
      EXPECT_TRUE(a == ReadAll(outs[1] + "/" + c.name + f)) << c.name << f << " differs";
    }
  }
}

}  // namespace
}  // namespace wheelins::smoother
