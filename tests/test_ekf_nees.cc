// Monte-Carlo NEES of the Wheel-INS EKF (issue 4, "the covariance is
// honest"): 20 runs of the 65 s smoke route (data/smoke/simulation.yaml,
// figure eight with an 8 deg hill and two stops), seeds 1..20 (same motion,
// new sensor errors and noise), simulated in memory, the filter with its
// defaults and the generated run config (earth_rotation on: the simulated
// gyros sense it).
//
// Per epoch k and run i (frames: wheelins/core/conventions.h):
//   position  e = p_imu_hat - p_imu_true,  NEES = e^T P_pp^-1 e   (3 dof, full
//             3x3 block of P at factors::kPos);
//   heading   e = psi_v_hat - psi_v_true (wrapped), psi_v the heading of the
//             axle's horizontal projection minus AxleYaw (the models' level
//             vehicle frame); with a^n = C_n_b C_b_w e_x and the attitude
//             error a_true = Exp(phi) a_hat ~ a_hat - [a_hat x] phi,
//             J = dpsi/da * (-[a_hat x]), dpsi/da = [-a_E, a_N, 0] / (a_N^2 + a_E^2),
//             NEES = e^2 / (J P_phiphi J^T)   (1 dof).
// A consistency test needs the truth to be drawn from the prior the filter
// is given: the generated config starts exactly at the truth, so each run
// draws its initial position error from N(0, diag(initial.position_std^2))
// and its attitude error phi0 (n frame, as P0) from N(0, diag(tilt^2, tilt^2,
// yaw^2)), C_n_b(0) = Exp(phi0) C_n_b_true(0), with the std the filter's P0
// uses (wheel_ins_filter.cc). The initial velocity is exact (at rest) while
// P0 gives it initial.velocity_std; the first second after initialisation
// is left out (the wheel updates settle it).
// The MC average over N runs at one epoch follows chi2(N dof) / N for an
// honest filter; its time average over the epochs after the first second
// must lie inside the two-sided 95 % band
//   [Q(N dof, 0.025) / N, Q(N dof, 0.975) / N],  Q from ekf/chi_square.h.
#include <gtest/gtest.h>
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <vector>

#include "support/nees.h"
#include "wheelins/core/config.h"
#include "wheelins/core/rotation.h"
#include "wheelins/ekf/chi_square.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins {
namespace ekf {
namespace {

constexpr int kRuns = 20;
constexpr int kPosDof = 3;
constexpr int kHeadingDof = 1;
constexpr double kBandLow = 0.025;   // two-sided 95 % band
constexpr double kBandHigh = 0.975;
constexpr double kSkipAfterInit = 1.0;  // [s] after initialisation (P0 from the config)
constexpr double kTimeTolerance = 1e-6;  // [s]
constexpr unsigned kInitialErrorSeed = 4242;  // draws of the initial errors

struct EpochNees {
  std::vector<double> position;  // summed over runs, per epoch since init
  std::vector<double> heading;
  std::vector<double> time;
};

// Vehicle heading and initial-error draws (tests/support/nees.h).
using testsupport::AxleHeading;
using testsupport::WithInitialErrors;

void RunOne(const simulator::Dataset& d, const RunConfig& config, const EkfOptions& options,
            EpochNees* acc) {
  WheelInsFilter filter(config, options);
  const TruthSeries& truth = d.wheel.truth;
  const double rate = 1.0 / (truth[1].t - truth[0].t);
  std::size_t epoch = 0;
  filter.SetEpochCallback([&](const WheelInsFilter& f) {
    const NavState& nav = f.ekf().nav();
    const auto k = static_cast<std::size_t>(std::llround((nav.t - truth.front().t) * rate));
    ASSERT_LT(k, truth.size());
    const TruthRecord& tr = truth[k];
    ASSERT_NEAR(tr.t, nav.t, kTimeTolerance);
    const Covariance& P = f.ekf().P();
    const Vec3 e_p = nav.p_n - tr.p_imu_n;
    const Mat3 P_pp = P.block<3, 3>(factors::kPos, factors::kPos);
    const double nees_p = e_p.dot(P_pp.ldlt().solve(e_p));
    Eigen::RowVector3d J;
    const double psi = AxleHeading(nav.C_n_b(), f.config(), &J);
    const double e_psi = WrapPi(psi - tr.rpy_vehicle.z());
    const double var_psi = (J * P.block<3, 3>(factors::kAtt, factors::kAtt) * J.transpose())(0);
    const double nees_h = e_psi * e_psi / var_psi;
    if (acc->position.size() <= epoch) {
      acc->position.push_back(0.0);
      acc->heading.push_back(0.0);
      acc->time.push_back(nav.t - f.stats().first_time);
    }
    acc->position[epoch] += nees_p;
    acc->heading[epoch] += nees_h;
    ++epoch;
  });
  for (const ImuSample& s : d.wheel.samples) filter.AddImu(s);
  filter.Finish();
  EXPECT_GT(filter.stats().zupt.accepted, 0) << "the route has stops";
  EXPECT_GT(filter.stats().zihr.accepted, 0);
  EXPECT_EQ(filter.stats().wheel.rejected, 0) << "an honest model passes a 0.9999 gate";
}

struct NeesResult {
  double position = 0.0;  // time average of the MC-average NEES
  double heading = 0.0;
  int epochs = 0;
};

NeesResult MonteCarloNees(const EkfOptions& options) {
  NeesResult out;
  simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
      std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
  // The run config the simulator writes for this route (sensor class noise,
  // true installation, exact start), read back through the config reader.
  const std::string dir =
      (std::filesystem::temp_directory_path() / "wheelins_test_ekf_nees").string();
  sim.seed = 1;
  simulator::WriteDataset(sim, simulator::Simulate(sim), dir);
  RunConfig config = LoadRunConfig(dir + "/wheel_imu.yaml");
  config.mechanization.earth_rotation = true;  // sensed by the simulated gyros
  EXPECT_TRUE(config.initial.attitude_rpy.has_value()) << "the generated config gives C_n_b(0)";
  if (!config.initial.attitude_rpy) return out;
  std::mt19937 rng(kInitialErrorSeed);

  EpochNees acc;
  std::size_t epochs = 0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim.seed = static_cast<std::uint64_t>(seed);
    const simulator::Dataset d = simulator::Simulate(sim);
    RunOne(d, WithInitialErrors(config, &rng), options, &acc);
    epochs = epochs == 0 ? acc.position.size() : std::min(epochs, acc.position.size());
  }
  double pos_sum = 0.0, head_sum = 0.0;
  for (std::size_t k = 0; k < epochs; ++k) {
    if (acc.time[k] <= kSkipAfterInit) continue;
    pos_sum += acc.position[k] / kRuns;
    head_sum += acc.heading[k] / kRuns;
    ++out.epochs;
  }
  if (out.epochs > 0) {
    out.position = pos_sum / out.epochs;
    out.heading = head_sum / out.epochs;
  }
  return out;
}

double BandLow(int dof) { return ChiSquareQuantile(kRuns * dof, kBandLow) / kRuns; }
double BandHigh(int dof) { return ChiSquareQuantile(kRuns * dof, kBandHigh) / kRuns; }

// The defaults: ZIHR as zero heading rate, the road-slope NHC noise.
TEST(EkfNees, MonteCarloAverageInsideChiSquareBand) {
  const EkfOptions options;
  const NeesResult r = MonteCarloNees(options);
  ASSERT_GT(r.epochs, 0);
  std::printf("NEES over %d runs, %d epochs: position %.3f in [%.3f, %.3f], heading %.3f in "
              "[%.3f, %.3f]\n",
              kRuns, r.epochs, r.position, BandLow(kPosDof), BandHigh(kPosDof), r.heading,
              BandLow(kHeadingDof), BandHigh(kHeadingDof));
  EXPECT_GE(r.position, BandLow(kPosDof));
  EXPECT_LE(r.position, BandHigh(kPosDof));
  EXPECT_GE(r.heading, BandLow(kHeadingDof));
  EXPECT_LE(r.heading, BandHigh(kHeadingDof));
}

// Why the slope noise exists: the paper's level-vehicle NHC (no slope
// noise) is overconfident in position on this route's 8 deg hill.
TEST(EkfNees, LevelVehicleNhcIsOverconfidentOnAHill) {
  EkfOptions options;
  options.road_slope_std = 0.0;
  const NeesResult r = MonteCarloNees(options);
  ASSERT_GT(r.epochs, 0);
  std::printf("level NHC: position NEES %.3f (band upper %.3f)\n", r.position, BandHigh(kPosDof));
  EXPECT_GT(r.position, BandHigh(kPosDof));
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
