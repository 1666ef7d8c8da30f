// The EKF's first-estimate transition (ekf/error_state_ekf.h, "First-estimate
// transition"; EkfOptions::first_estimate_jacobians; docs/ekf.md
// "First-estimate Jacobians"):
//  - T_k maps the heading null space N(x_k|k-1) of the prior estimate onto
//    N(x_k|k) of the corrected one, N from numeric differentiation of a
//    rotation of the whole navigation solution (any axis: the map is linear
//    in the axis), and the update applies P <- T P T^T with the correction it
//    made;
//  - end to end (the smoke route, data/smoke/simulation.yaml, MEMS errors,
//    several seeds): the heading std with the option does not fall below the
//    std of the same filter on the same motion without sensor errors (whose
//    estimates stay at the truth: the model's information, docs/smoother.md
//    "The bound"), while without it it does.
// Frames, signs, units: wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "support/ekf_core_inputs.h"
#include "support/nees.h"
#include "wheelins/core/config.h"
#include "wheelins/core/rotation.h"
#include "wheelins/ekf/error_state_ekf.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins {
namespace ekf {
namespace {

using factors::kAtt;
using factors::kPos;
using factors::kVel;

constexpr double kStep = 1e-6;  // [rad] numeric differentiation of a rotation
// [s] of driving at 10 m/s (the spurious heading information grows with
// the updates and the net yaw), and the number of simulated sensors.
constexpr double kDriveDuration = 300.0;
constexpr int kSeeds = 3;

NavState PriorState() {
  NavState s;
  s.t = 10.0;
  s.p_n = Vec3(30.0, -20.0, 1.0);
  s.v_n = Vec3(8.2, 3.7, -0.05);
  s.q_n_b = QuatFromEuler(Vec3(0.7, 0.1, 2.0));
  return s;
}

// d/dtheta of (R(theta a) x) (-) x at theta = 0: the rotation of position,
// velocity and attitude about the n-frame axis a, in the error state.
StateVector NumericNullSpace(const NavState& x, const Vec3& a) {
  auto error = [&](double theta) {
    const Mat3 R = ExpSO3<double>(Vec3(theta * a));
    StateVector dx = StateVector::Zero();
    dx.segment<3>(kPos) = R * x.p_n - x.p_n;
    dx.segment<3>(kVel) = R * x.v_n - x.v_n;
    dx.segment<3>(kAtt) = LogSO3(Mat3(R * x.C_n_b() * x.C_n_b().transpose()));
    return dx;
  };
  return (error(kStep) - error(-kStep)) / (2.0 * kStep);
}

using testsupport::RandomCovariance;

TEST(EkfFirstEstimate, TransportMapsTheHeadingNullSpaceOfThePriorOntoThePosterior) {
  const NavState prior = PriorState();
  // A correction of every navigation block (and an IMU error).
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(factors::kFull);
  dx.segment<3>(kPos) = Vec3(0.8, -1.1, 0.2);
  dx.segment<3>(kVel) = Vec3(0.05, 0.03, -0.02);
  dx.segment<3>(kAtt) = Vec3(1e-3, -2e-3, 3e-2);
  dx(factors::kBg) = 1e-4;
  NavState post = prior;
  ImuErrors errors;
  factors::ApplyCorrection(dx, factors::ErrorStateLayout::Full(), &post, &errors);

  // T built densely from the header's blocks.
  Covariance T = Covariance::Identity();
  T.block<3, 3>(kPos, kAtt) = -Skew<double>(Vec3(dx.segment<3>(kPos)));
  T.block<3, 3>(kVel, kAtt) = -Skew<double>(Vec3(dx.segment<3>(kVel)));
  for (const Vec3& a : {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0.3, -0.5, 0.8).normalized()}) {
    const StateVector n_prior = NumericNullSpace(prior, a);
    const StateVector n_post = NumericNullSpace(post, a);
    EXPECT_LT((T * n_prior - n_post).cwiseAbs().maxCoeff(), 1e-6)
        << "axis " << a.transpose() << "\nT N(prior) " << (T * n_prior).transpose()
        << "\nN(post)    " << n_post.transpose();
    // Without T the two differ by the correction (what the plain EKF misses).
    EXPECT_GT((n_prior - n_post).cwiseAbs().maxCoeff(), 1e-2);
  }

  // The block-wise transport equals T P T^T.
  std::mt19937 rng(3);
  Covariance P = Covariance::Zero();  // the full layout's entries (no axle coupling)
  P.topLeftCorner(factors::kFull, factors::kFull) =
      RandomCovariance(&rng).topLeftCorner(factors::kFull, factors::kFull);
  MechanizationOptions mech;
  ErrorStateEkf ekf(mech, testsupport::TestNoise(), factors::ErrorStateLayout::Full());
  ekf.Initialize(post, errors, P);
  ekf.TransportAfterCorrection(dx.segment<3>(kPos), dx.segment<3>(kVel));
  const Covariance expected = T * P * T.transpose();
  EXPECT_LT((ekf.P() - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff());
}

TEST(EkfFirstEstimate, UpdateAppliesTheTransportWithItsOwnCorrection) {
  std::mt19937 rng(5);
  const Covariance P0 = RandomCovariance(&rng);
  MechanizationOptions mech;
  ErrorStateEkf plain(mech, testsupport::TestNoise(), factors::ErrorStateLayout::Full());
  ErrorStateEkf fej(mech, testsupport::TestNoise(), factors::ErrorStateLayout::Full());
  fej.set_first_estimate_jacobians(true);
  plain.Initialize(PriorState(), ImuErrors(), P0);
  fej.Initialize(PriorState(), ImuErrors(), P0);
  std::normal_distribution<double> nd;
  const int m = 3;
  MeasJacobian H = MeasJacobian::Zero(m, kStateMax);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < kStateMax; ++j) H(i, j) = nd(rng);
  const MeasCovariance R = MeasCovariance::Identity(m, m) * 1e-3;
  MeasVector r(m);
  r << 0.3, -0.2, 0.1;
  ASSERT_TRUE(plain.Update(r, H, R, 0.0).accepted);
  ASSERT_TRUE(fej.Update(r, H, R, 0.0).accepted);
  // Same correction; P transported with it.
  EXPECT_LT((plain.nav().p_n - fej.nav().p_n).norm(), 1e-12);
  const Vec3 dp = plain.nav().p_n - PriorState().p_n;
  const Vec3 dv = plain.nav().v_n - PriorState().v_n;
  ASSERT_GT(dp.norm(), 1e-3);
  ErrorStateEkf expected(mech, testsupport::TestNoise(), factors::ErrorStateLayout::Full());
  expected.Initialize(plain.nav(), plain.errors(), plain.P());
  expected.TransportAfterCorrection(dp, dv);
  EXPECT_LT((fej.P() - expected.P()).cwiseAbs().maxCoeff(),
            1e-9 * expected.P().cwiseAbs().maxCoeff());
}

// Final heading std [rad] of the filter on `d` (vehicle heading, nees.h).
double FinalHeadingStd(const simulator::Dataset& d, const RunConfig& config, bool fej) {
  EkfOptions options;
  options.first_estimate_jacobians = fej;
  WheelInsFilter filter(config, options);
  for (const ImuSample& s : d.wheel.samples) filter.AddImu(s);
  filter.Finish();
  Eigen::RowVector3d J;
  testsupport::AxleHeading(filter.ekf().nav().C_n_b(), config, &J);
  return std::sqrt((J * filter.ekf().P().block<3, 3>(kAtt, kAtt) * J.transpose())(0));
}

TEST(EkfFirstEstimate, HeadingStdDoesNotFallBelowTheTruthLinearisedStd) {
  // A car wheel at 10 m/s on a figure eight of 30 m lobes (the axle-coupling
  // test's route) with a MEMS gyro and accelerometer.
  simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
      std::string(WHEELINS_TEST_DATA_DIR) + "/coupling/strong_spin_coupling.yaml");
  sim.wheel_sensor = "mems";
  sim.wheel_errors = simulator::SensorClass(sim.wheel_sensor);
  sim.speed.phases.back().duration = kDriveDuration;
  const std::string dir =
      (std::filesystem::temp_directory_path() / "wheelins_test_ekf_first_estimate").string();
  sim.seed = 1;
  simulator::WriteDataset(sim, simulator::Simulate(sim), dir);
  // The generated config: MEMS noise keys, exact start; the same for the
  // error-free data (same motion), with its mechanization.
  const RunConfig mems = LoadRunConfig(dir + "/wheel_imu.yaml");
  simulator::SimulationConfig exact_sim = sim;
  exact_sim.DisableErrors();
  RunConfig exact = mems;
  exact.mechanization.earth_rotation = exact_sim.earth_rotation;
  const simulator::Dataset exact_data = simulator::Simulate(exact_sim);
  const double reference = FinalHeadingStd(exact_data, exact, false);
  EXPECT_NEAR(FinalHeadingStd(exact_data, exact, true) / reference, 1.0, 1e-3)
      << "at the truth the transport is the identity";
  for (int seed = 1; seed <= kSeeds; ++seed) {
    sim.seed = static_cast<std::uint64_t>(seed);
    const simulator::Dataset d = simulator::Simulate(sim);
    const double plain = FinalHeadingStd(d, mems, false) / reference;
    const double fej = FinalHeadingStd(d, mems, true) / reference;
    std::printf("seed %d: heading std / truth-linearised: plain %.4f, first-estimate %.4f\n", seed,
                plain, fej);
    EXPECT_GT(fej, 0.995) << "seed " << seed;
    EXPECT_LT(plain, fej) << "seed " << seed;
  }
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
