// The sliding-window smoother (smoother/sliding_window.h), end to end on the
// simulated smoke route (data/smoke/simulation.yaml, simulated in memory):
//   - a window as long as the data, solved at the end, is the batch
//     smoother (same front end, factors and prior): same node states;
//   (the Monte-Carlo NEES is tests/test_smoother_window_nees.cc, label long);
//   - causal and smoothed outputs cover every epoch, and a gap longer than
//     the window is handled (the run goes on, outputs finite);
//   - a NaN in the window (a failed solve, a non-finite node after the
//     solve) restarts the window from the EKF front end and the run goes on;
//   - the newest node's covariance by sparse Cholesky (the default) equals
//     the reference elimination along the chain.
// Frames, signs, units: wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "wheelins/ekf/navigator.h"
#include "wheelins/core/config.h"
#include "support/smoke_dataset.h"
#include "support/smoother_gap_runs.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/graph_factors.h"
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
  std::vector<estimation::OutputEpoch> batch_epochs;
  batch.Epochs([&](const estimation::OutputEpoch& e) { batch_epochs.push_back(e); });

  WindowOptions w;
  w.window = 1e9;
  w.solve_every = 1000000;  // solved once, at the end
  w.covariance = false;
  SlidingWindowSmoother window(s.config, ekf_options, options, w);
  std::vector<estimation::OutputEpoch> smoothed;
  std::size_t causal = 0;
  window.SetSmoothedSink([&](const estimation::OutputEpoch& e) { smoothed.push_back(e); });
  window.SetCausalSink([&](const estimation::OutputEpoch&) { ++causal; });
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

// A gap of 4 s, longer than the 2-s window, cut while driving (the 2 m/s
// phase of the smoke route): the window is split (docs/smoother.md "Gaps":
// a new window from the EKF front end's re-acquired state), every epoch is
// written and finite, and the estimate after the gap is right: its extra
// horizontal error against the same run without the gap is at most a fifth
// of the distance driven in the gap once the re-acquisition has settled,
// and at most that distance at the end of the route (the bounds of
// test_smoother_gaps.cc, +5 cm). An estimate that restarted where the gap
// began would be off by the whole distance driven in the gap.
struct GapRun {
  test::RunTrack track;  // causal vehicle track
  std::size_t smoothed = 0;
  bool finite = true;
  WindowStats stats;
};

GapRun RunWindowOn(const Smoke& s, const test::FlaggedImu& imu) {
  WindowOptions w;
  w.window = 2.0;
  w.covariance = false;
  SlidingWindowSmoother window(s.config, ekf::EkfOptions(), FastOptions(), w);
  GapRun r;
  test::SmootherTrack causal;
  window.SetCausalSink([&](const estimation::OutputEpoch& e) { test::AddEpoch(e, &causal); });
  window.SetSmoothedSink([&](const estimation::OutputEpoch& e) {
    ++r.smoothed;
    r.finite = r.finite && e.nav.p_n.allFinite();
  });
  for (std::size_t i = 0; i < imu.samples.size(); ++i) window.AddImu(imu.samples[i], imu.after_gap[i]);
  window.Finish();
  r.track = causal.track;
  r.finite = r.finite && causal.finite;
  r.stats = window.stats();
  return r;
}

// Largest horizontal distance between the tracks a and b (b has every epoch
// of a) over the epochs of a after t.
double MaxHorizontalDifferenceAfter(const test::RunTrack& a, const test::RunTrack& b, double t) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.t.size(); ++i) {
    if (a.t[i] > t) d = std::max(d, test::HorizontalDifferenceAt(a, b, a.t[i]));
  }
  return d;
}

TEST(SlidingWindow, GapLongerThanTheWindow) {
  const Smoke s = LoadSmoke("wheelins_test_window_gap");
  const simulator::Dataset d = simulator::Simulate(s.sim);
  const ImuSeries& imu = d.wheel.samples;
  const double gap = 4.0;     // [s]
  const double settle = 1.0;  // [s] after the re-acquisition window
  const ekf::EkfOptions ekf_options;
  const double t_gap = test::FindMovingStart(imu, s.config.installation, imu.front().t + 43.0,
                                             /*min_speed=*/1.0,
                                             gap + ekf_options.reacquisition.window + settle);
  ASSERT_FALSE(std::isnan(t_gap)) << "no drive to cut";
  const double t_after = t_gap + gap + ekf_options.reacquisition.window + settle;
  const test::FlaggedImu whole = test::Unflagged(imu);
  const test::FlaggedImu cut = test::CutGap(imu, t_gap, gap);
  const GapRun ref = RunWindowOn(s, whole);
  const GapRun r = RunWindowOn(s, cut);
  EXPECT_TRUE(r.finite);
  EXPECT_GT(r.stats.marginalizations, 0u);
  EXPECT_GE(r.stats.gaps, 1u);
  EXPECT_GE(r.stats.splits, 1u);
  EXPECT_EQ(ref.stats.splits, 0u);
  EXPECT_GT(r.track.t.size(), cut.samples.size() / 2);
  EXPECT_EQ(r.track.t.size(), r.smoothed);
  const test::RunTrack ekf_whole = test::RunFilter(s.config, ekf::EkfOptions(), whole);
  const test::RunTrack ekf_cut = test::RunFilter(s.config, ekf::EkfOptions(), cut);
  const double driven = test::DistanceDriven(imu, s.config.installation, t_gap, gap);
  const double window_final = test::FinalHorizontalDifference(r.track, ref.track);
  const double ekf_final = test::FinalHorizontalDifference(ekf_cut, ekf_whole);
  const double window_after = test::HorizontalDifferenceAt(r.track, ref.track, t_after);
  const double ekf_after = test::HorizontalDifferenceAt(ekf_cut, ekf_whole, t_after);
  const double window_max = MaxHorizontalDifferenceAfter(r.track, ref.track, t_after);
  std::printf("gap %.1f s at %.2f s, %.2f m driven: extra horizontal error after it / largest "
              "from then / at the end: window %.3f / %.3f / %.3f m (EKF %.3f / - / %.3f m)\n",
              gap, t_gap, driven, window_after, window_max, window_final, ekf_after, ekf_final);
  ASSERT_GT(driven, 4.0) << "the gap must be cut while driving";
  EXPECT_GT(window_final, 0.0);  // the gap did change the run
  EXPECT_LE(window_after, 0.2 * driven + 0.05);
  EXPECT_LE(window_max, 1.0 * driven + 0.05);
  EXPECT_LE(window_final, 1.0 * driven + 0.05);
}


// Fault injection: a NaN written into the newest node just before a solve
// (Ceres fails) or just after it (a non-finite node), once, 30 s into the
// route. The failure is reported with its time and cause, the window
// restarts, the run goes on with every epoch written and finite, and it
// ends as accurate as the same run without the fault.
struct FaultRun {
  WindowStats stats;
  RunEvents events;
  std::size_t causal = 0, smoothed = 0;
  bool finite = true;
  double max_error = 0.0;  // [m] horizontal, causal, against the truth
};

FaultRun RunWithFault(const Smoke& s, const simulator::Dataset& d, bool inject,
                      SlidingWindowSmoother::SolvePhase phase, double* t_fault) {
  WindowOptions w;
  w.window = 2.0;
  w.covariance = false;
  SlidingWindowSmoother window(s.config, ekf::EkfOptions(), FastOptions(), w);
  const double t_inject = d.wheel.samples.front().t + 30.0;
  bool injected = false;
  if (inject) {
    window.SetSolveHook([&](SlidingWindowSmoother::SolvePhase p, Node* newest) {
      if (injected || p != phase || newest->t < t_inject) return;
      newest->p_n[0] = std::numeric_limits<double>::quiet_NaN();
      *t_fault = newest->t;
      injected = true;
    });
  }
  FaultRun r;
  const TruthSeries& truth = d.wheel.truth;
  const double rate = 1.0 / (truth[1].t - truth[0].t);
  window.SetCausalSink([&](const estimation::OutputEpoch& e) {
    ++r.causal;
    r.finite = r.finite && e.nav.p_n.allFinite() && e.vehicle.p_n.allFinite();
    const auto k = static_cast<std::size_t>(std::llround((e.nav.t - truth.front().t) * rate));
    if (k < truth.size()) {
      r.max_error = std::max(r.max_error, (e.nav.p_n - truth[k].p_imu_n).head<2>().norm());
    }
  });
  window.SetSmoothedSink([&](const estimation::OutputEpoch& e) {
    ++r.smoothed;
    r.finite = r.finite && e.nav.p_n.allFinite();
  });
  for (const ImuSample& x : d.wheel.samples) window.AddImu(x, false);
  window.Finish();
  EXPECT_EQ(injected, inject);
  r.stats = window.stats();
  r.events = window.events();
  return r;
}

// `cause` is in the failure, and so are the factor that cannot be evaluated
// (its type and time, as the batch smoother names it) and the node's state
// that holds the NaN; never Ceres' parameter-block address, on one line.
void ExpectRestart(SlidingWindowSmoother::SolvePhase phase, const std::string& cause) {
  const Smoke s = LoadSmoke("wheelins_test_window_restart");
  const simulator::Dataset d = simulator::Simulate(s.sim);
  double t_fault = 0.0;
  const FaultRun ref = RunWithFault(s, d, false, phase, &t_fault);
  const FaultRun r = RunWithFault(s, d, true, phase, &t_fault);
  EXPECT_EQ(ref.stats.restarts, 0u);
  EXPECT_EQ(r.stats.restarts, 1u);
  ASSERT_EQ(r.stats.failures.size(), 1u);
  const std::string& f = r.stats.failures.front();
  std::printf("failure: %s\n", f.c_str());
  EXPECT_NE(f.find(GraphTimeString(t_fault)), std::string::npos) << f;
  EXPECT_NE(f.find(cause), std::string::npos) << f;
  // The IMU factor into the faulty node: "IMU factor t = <a> s .. <t_fault> s".
  const std::size_t factor = f.find("IMU factor t = ");
  EXPECT_NE(factor, std::string::npos) << f;
  EXPECT_NE(f.find(".. " + std::to_string(t_fault) + " s cannot be evaluated", factor),
            std::string::npos)
      << f;
  EXPECT_NE(f.find("the node at " + GraphTimeString(t_fault) + " is not finite after the solve (p_n)"),
            std::string::npos)
      << f;
  EXPECT_EQ(f.find("0x"), std::string::npos) << f;
  EXPECT_EQ(f.find('\n'), std::string::npos) << f;
  // The restart is a run event at the failed node's time, with the failure
  // as its detail (wheelins_run: summary.txt, events.csv, scores.json).
  std::size_t restarts = 0;
  for (const RunEvent& e : r.events) {
    if (e.kind != RunEventKind::kRestart) continue;
    ++restarts;
    EXPECT_NEAR(e.t, t_fault, kTimeTolerance);
    EXPECT_EQ(e.detail, f);
  }
  EXPECT_EQ(restarts, 1u);
  for (const RunEvent& e : ref.events) EXPECT_NE(e.kind, RunEventKind::kRestart);
  // The run went on: every epoch, finite, as many solves (one per node).
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(r.causal, ref.causal);
  EXPECT_EQ(r.smoothed, ref.smoothed);
  EXPECT_EQ(r.stats.nodes, ref.stats.nodes);
  EXPECT_GT(r.stats.marginalizations, 0u);
  // Restarted from the EKF's state and covariance at that epoch: the
  // estimate stays as good as without the fault (within 50 % of its
  // largest horizontal error, and 5 cm).
  std::printf("max horizontal error: %.4f m with the fault, %.4f m without\n", r.max_error,
              ref.max_error);
  EXPECT_LT(r.max_error, 1.5 * ref.max_error + 0.05);
}

TEST(SlidingWindow, RestartAfterAFailedSolve) {
  ExpectRestart(SlidingWindowSmoother::SolvePhase::kBefore, "the window solve failed");
}

TEST(SlidingWindow, RestartAfterANonFiniteNode) {
  ExpectRestart(SlidingWindowSmoother::SolvePhase::kAfter, "is not finite after the solve");
}

// The newest node's covariance (std.txt, NEES): the sparse Cholesky of the
// window's information (default) against the reference elimination along
// the chain, at every node of the smoke route (5 s window).
TEST(SlidingWindow, NewestCovarianceByCholeskyEqualsElimination) {
  const Smoke s = LoadSmoke("wheelins_test_window_cov");
  const simulator::Dataset d = simulator::Simulate(s.sim);
  std::vector<NodeCovariance> by[2];
  for (int method = 0; method < 2; ++method) {
    WindowOptions w;
    w.covariance_by_elimination = method == 1;
    SlidingWindowSmoother window(s.config, ekf::EkfOptions(), FastOptions(), w);
    window.SetNodeSink([&](const Node&, const NodeCovariance& P) { by[method].push_back(P); });
    for (const ImuSample& x : d.wheel.samples) window.AddImu(x, false);
    window.Finish();
  }
  ASSERT_EQ(by[0].size(), by[1].size());
  ASSERT_GT(by[0].size(), 10u);
  double worst = 0.0;
  for (std::size_t k = 0; k < by[0].size(); ++k) {
    const NodeCovariance& A = by[0][k];
    const NodeCovariance& B = by[1][k];
    ASSERT_TRUE(A.allFinite());
    EXPECT_GT(A.diagonal().minCoeff(), 0.0);
    // Relative to the diagonal: D^-1/2 (A - B) D^-1/2.
    const Eigen::VectorXd d = B.diagonal().cwiseSqrt().cwiseInverse();
    worst = std::max(worst, (d.asDiagonal() * (A - B) * d.asDiagonal()).cwiseAbs().maxCoeff());
  }
  std::printf("Cholesky vs elimination: largest scaled difference %.3g over %zu nodes\n", worst,
              by[0].size());
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
