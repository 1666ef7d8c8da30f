// Monte-Carlo NEES of the sliding-window smoother (smoother/sliding_window.h)
// on the simulated smoke route, 20 runs (seeds 1..20): the window's marginal
// covariance of its newest node (the causal estimate, 5 s window,
// marginalization on) against the truth at each node, time-averaged MC NEES
// inside the two-sided 95 % chi-square band, as the EKF's test
// (tests/test_ekf_nees.cc: the same initial-error draws, NEES definitions,
// band and skipped first second). With and without first-estimate
// Jacobians (marginalization.h). ctest label long (about 20 s CPU each).
// Frames, signs, units: wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <vector>

#include "wheelins/ekf/navigator.h"
#include "wheelins/core/config.h"
#include "support/nees.h"
#include "support/smoke_dataset.h"
#include "wheelins/core/rotation.h"
#include "wheelins/ekf/chi_square.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"
#include "wheelins/smoother/sliding_window.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr int kRuns = 20;
constexpr int kPosDof = 3;
constexpr int kHeadingDof = 1;
constexpr double kBandLow = 0.025;
constexpr double kBandHigh = 0.975;
constexpr double kSkipAfterInit = 1.0;  // [s]
constexpr double kTimeTolerance = 1e-6;  // [s]
constexpr unsigned kInitialErrorSeed = 4242;

using Smoke = testsupport::SmokeDataset;
Smoke LoadSmoke(const char* dir_name) { return testsupport::WriteSmokeDataset(dir_name); }

SmootherOptions FastOptions() {
  SmootherOptions o;
  o.covariance = false;
  return o;
}

using testsupport::AxleHeading;
using testsupport::WithInitialErrors;

struct NeesResult {
  double position = 0.0;
  double heading = 0.0;
  int epochs = 0;
};

NeesResult WindowNees(const WindowOptions& w) {
  NeesResult out;
  Smoke s = LoadSmoke("wheelins_test_window_nees");
  if (!s.config.initial.attitude_rpy) return out;
  std::mt19937 rng(kInitialErrorSeed);
  std::vector<double> pos, head, time;
  std::size_t epochs = 0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    s.sim.seed = static_cast<std::uint64_t>(seed);
    const simulator::Dataset d = simulator::Simulate(s.sim);
    const RunConfig config = WithInitialErrors(s.config, &rng);
    SlidingWindowSmoother window(config, ekf::EkfOptions(), FastOptions(), w);
    const TruthSeries& truth = d.wheel.truth;
    const double rate = 1.0 / (truth[1].t - truth[0].t);
    std::size_t epoch = 0;
    double t0 = -1.0;
    window.SetNodeSink([&](const Node& n, const NodeCovariance& P) {
      if (t0 < 0.0) t0 = n.t;
      const auto k = static_cast<std::size_t>(std::llround((n.t - truth.front().t) * rate));
      ASSERT_LT(k, truth.size());
      const TruthRecord& tr = truth[k];
      ASSERT_NEAR(tr.t, n.t, kTimeTolerance);
      const NavState nav = n.Nav();
      const Vec3 e_p = nav.p_n - tr.p_imu_n;
      const Mat3 P_pp = P.block<3, 3>(factors::kPos, factors::kPos);
      Eigen::RowVector3d J;
      const double psi = AxleHeading(nav.C_n_b(), config, &J);
      const double e_psi = WrapPi(psi - tr.rpy_vehicle.z());
      const double var_psi =
          (J * P.block<3, 3>(factors::kAtt, factors::kAtt) * J.transpose())(0);
      if (pos.size() <= epoch) {
        pos.push_back(0.0);
        head.push_back(0.0);
        time.push_back(n.t - t0);
      }
      pos[epoch] += e_p.dot(P_pp.ldlt().solve(e_p));
      head[epoch] += e_psi * e_psi / var_psi;
      ++epoch;
    });
    for (const ImuSample& x : d.wheel.samples) window.AddImu(x);
    window.Finish();
    EXPECT_TRUE(window.stats().failures.empty());
    EXPECT_GT(window.stats().marginalizations, 0u);
    epochs = epochs == 0 ? pos.size() : std::min(epochs, epoch);
  }
  double ps = 0.0, hs = 0.0;
  for (std::size_t k = 0; k < epochs; ++k) {
    if (time[k] <= kSkipAfterInit) continue;
    ps += pos[k] / kRuns;
    hs += head[k] / kRuns;
    ++out.epochs;
  }
  if (out.epochs > 0) {
    out.position = ps / out.epochs;
    out.heading = hs / out.epochs;
  }
  return out;
}

double BandLow(int dof) { return ekf::ChiSquareQuantile(kRuns * dof, kBandLow) / kRuns; }
double BandHigh(int dof) { return ekf::ChiSquareQuantile(kRuns * dof, kBandHigh) / kRuns; }

TEST(SlidingWindowNees, MonteCarloAverageInsideChiSquareBand) {
  WindowOptions w;  // defaults: 5 s window, marginalization on
  const NeesResult r = WindowNees(w);
  ASSERT_GT(r.epochs, 0);
  std::printf("window NEES over %d runs, %d node epochs: position %.3f in [%.3f, %.3f], heading "
              "%.3f in [%.3f, %.3f]\n",
              kRuns, r.epochs, r.position, BandLow(kPosDof), BandHigh(kPosDof), r.heading,
              BandLow(kHeadingDof), BandHigh(kHeadingDof));
  EXPECT_GE(r.position, BandLow(kPosDof));
  EXPECT_LE(r.position, BandHigh(kPosDof));
  EXPECT_GE(r.heading, BandLow(kHeadingDof));
  EXPECT_LE(r.heading, BandHigh(kHeadingDof));
}

TEST(SlidingWindowNees, FirstEstimateJacobians) {
  WindowOptions w;
  w.first_estimates = true;
  const NeesResult r = WindowNees(w);
  ASSERT_GT(r.epochs, 0);
  std::printf("window NEES with first-estimate Jacobians: position %.3f in [%.3f, %.3f], heading "
              "%.3f in [%.3f, %.3f]\n",
              r.position, BandLow(kPosDof), BandHigh(kPosDof), r.heading, BandLow(kHeadingDof),
              BandHigh(kHeadingDof));
  EXPECT_GE(r.position, BandLow(kPosDof));
  EXPECT_LE(r.position, BandHigh(kPosDof));
  EXPECT_GE(r.heading, BandLow(kHeadingDof));
  EXPECT_LE(r.heading, BandHigh(kHeadingDof));
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
