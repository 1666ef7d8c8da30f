// The stacked several-IMU EKF (ekf/vehicle_ekf.h) end to end on a short
// simulated two-wheel run: the smoke route driven by a vehicle with a MEMS
// wheel IMU in each rear wheel (tests/data/vehicle_two_rear_wheels.yaml,
// simulated here with the simulator library and written as the dataset
// writer does). Each wheel's vehicle trajectory is scored against its own
// truth (evaluation::Score, drift at 20 m increments: the route is 68 m).
//  - the stacked EKF's drift MEAN and vehicle heading RMS of each wheel are
//    below the mean of the two single-wheel EKFs' (WheelInsFilter on each
//    wheel's own config);
//  - the rigid-axle ties are applied at (nearly) every wheel-update epoch
//    and few fail the gate;
//  - each chain's outputs are written into <out>/<name>/;
//  - the joint covariance [P_ii P_ij; P_ji P_jj] that the chains and the
//    cross-covariances make stays symmetric positive semi-definite, and
//    the ties correlate the chains (P_ij not zero);
//  - a vehicle of one IMU, or of two wheels on no common axle, is refused
//    with an InputError naming the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <Eigen/Eigenvalues>

#include "support/two_rear_wheels.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/vehicle_ekf.h"
#include "wheelins/evaluation/score.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"

namespace wheelins::ekf {
namespace {

constexpr double kDriftIncrement = 20.0;  // [m] (a 68 m route)
// Ties: at most this fraction of the wheel epochs untied or rejected.
constexpr double kMaxUntiedFraction = 0.05;

using TwoWheels = test::TwoRearWheels;
const TwoWheels& Data() {
  static const TwoWheels instance("ekf_vehicle");
  return instance;
}

std::vector<VehicleEkfChain> Chains(const TwoWheels& x) {
  std::vector<VehicleEkfChain> chains;
  for (const simulator::WheelImuSpec& w : x.config.wheel_imus) {
    VehicleEkfChain c;
    c.name = w.name;
    c.run = LoadRunConfig(x.dir + "/" + w.name + "/wheel_imu.yaml");
    c.p_v_wheel = w.position_v;
    c.steered = w.steered;
    chains.push_back(c);
  }
  return chains;
}

evaluation::Scores ScoreOf(const Trajectory& vehicle, const TruthSeries& truth) {
  evaluation::ScoreOptions options;
  options.drift_increment = kDriftIncrement;
  return evaluation::Score(vehicle, truth, options);
}

// The single-wheel EKF on one chain's own config.
evaluation::Scores SingleWheel(const VehicleEkfChain& chain, const TruthSeries& truth) {
  WheelInsFilter filter(chain.run, chain.options);
  Trajectory vehicle;
  filter.SetEpochCallback([&vehicle](const WheelInsFilter& f) { vehicle.push_back(f.Vehicle()); });
  const ImuData imu = ReadImu(chain.run.imu);
  for (std::size_t i = 0; i < imu.samples.size(); ++i) filter.AddImu(imu.samples[i], imu.AfterGap(i));
  filter.Finish();
  return ScoreOf(vehicle, truth);
}

TEST(VehicleEkf, StackedTwoRearWheelsBeatTheMeanOfTheSingleWheels) {
  const TwoWheels& x = Data();
  const std::vector<VehicleEkfChain> chains = Chains(x);
  ASSERT_EQ(chains.size(), 2u);
  ASSERT_EQ(x.dataset.wheels.size(), 2u);
  const std::string out = x.dir + "/out";
  const VehicleEkfResult result = RunVehicleEkf(chains, VehicleTieOptions(), out);
  ASSERT_EQ(result.chains.size(), 2u);
  double single_drift = 0.0, single_heading = 0.0;
  std::vector<evaluation::Scores> stacked;
  for (std::size_t i = 0; i < chains.size(); ++i) {
    const TruthSeries& truth = x.dataset.wheels[i].truth;
    const evaluation::Scores single = SingleWheel(chains[i], truth);
    single_drift += 0.5 * single.drift.mean;
    single_heading += 0.5 * single.heading.rms;
    stacked.push_back(ScoreOf(result.chains[i].vehicle, truth));
    std::printf("%s: single drift MEAN %.3f %%, heading RMS %.3f deg; stacked %.3f %%, %.3f deg\n",
                chains[i].name.c_str(), 100.0 * single.drift.mean, single.heading.rms * kRadToDeg,
                100.0 * stacked.back().drift.mean, stacked.back().heading.rms * kRadToDeg);
    EXPECT_FALSE(result.chains[i].diverged) << chains[i].name;
    EXPECT_TRUE(std::filesystem::exists(out + "/" + chains[i].name + "/vehicle.txt"));
    EXPECT_TRUE(std::filesystem::exists(out + "/" + chains[i].name + "/summary.txt"));
  }
  for (std::size_t i = 0; i < chains.size(); ++i) {
    EXPECT_LT(stacked[i].drift.mean, single_drift) << chains[i].name;
    EXPECT_LT(stacked[i].heading.rms, single_heading) << chains[i].name;
  }
  ASSERT_EQ(result.ties.size(), 1u);
  const VehicleTieCount& t = result.ties.front();
  // A tie at (nearly) every wheel-update epoch of the two chains.
  const double epochs = static_cast<double>(std::min(result.chains[0].stats.wheel.attempted,
                                                     result.chains[1].stats.wheel.attempted));
  std::printf("ties: %lld accepted, %lld rejected, of %.0f wheel epochs\n",
              static_cast<long long>(t.accepted), static_cast<long long>(t.rejected), epochs);
  EXPECT_GT(epochs, 0.0);
  EXPECT_GE(static_cast<double>(t.accepted + t.rejected), (1.0 - kMaxUntiedFraction) * epochs);
  EXPECT_LE(static_cast<double>(t.rejected), kMaxUntiedFraction * static_cast<double>(t.accepted));
  EXPECT_LE(t.max_lag, VehicleTieOptions().max_lag);
  EXPECT_TRUE(std::filesystem::exists(out + "/summary.txt"));
}

TEST(VehicleEkf, JointCovarianceStaysPositiveSemiDefiniteAndTheTiesCorrelate) {
  const TwoWheels& x = Data();
  VehicleEkf v(Chains(x), VehicleTieOptions());
  std::vector<ImuData> imu;
  for (std::size_t i = 0; i < v.size(); ++i) imu.push_back(ReadImu(v.spec(i).run.imu));
  std::vector<std::size_t> next(v.size(), 0);
  double worst = 0.0;  // most negative eigenvalue / largest one, at every 1000th sample
  for (std::size_t fed = 0;; ++fed) {
    std::size_t c = v.size();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (next[i] < imu[i].samples.size() &&
          (c == v.size() || imu[i].samples[next[i]].t < imu[c].samples[next[c]].t)) {
        c = i;
      }
    }
    if (c == v.size()) break;
    v.AddImu(c, imu[c].samples[next[c]], imu[c].AfterGap(next[c]));
    ++next[c];
    if (fed % 1000 != 0 || !v.filter(0).initialized() || !v.filter(1).initialized()) continue;
    Eigen::MatrixXd P(2 * kStateMax, 2 * kStateMax);
    P << v.filter(0).ekf().P(), v.Cross(0, 1), v.Cross(1, 0), v.filter(1).ekf().P();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (P + P.transpose()));
    worst = std::min(worst, eig.eigenvalues().minCoeff() / eig.eigenvalues().maxCoeff());
    EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-9 * P.cwiseAbs().maxCoeff());
  }
  v.Finish();
  std::printf("joint P: most negative eigenvalue / largest %.2e\n", worst);
  EXPECT_GT(worst, -1e-9);
  EXPECT_GT(v.ties().front().accepted, 0);
  const Covariance P_01 = v.Cross(0, 1);
  const Mat3 P_pos = P_01.block<3, 3>(factors::kPos, factors::kPos);
  EXPECT_GT(P_pos.cwiseAbs().maxCoeff(), 0.0);
}

TEST(VehicleEkf, RefusesOneImuAndWheelsOnNoCommonAxle) {
  const TwoWheels& x = Data();
  std::vector<VehicleEkfChain> chains = Chains(x);
  const std::vector<VehicleEkfChain> one(chains.begin(), chains.begin() + 1);
  try {
    VehicleEkf v(one, VehicleTieOptions());
    ADD_FAILURE() << "one IMU accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("imus"), std::string::npos) << e.what();
  }
  chains[1].p_v_wheel.x() += 0.8;  // the right wheel moved to another axle
  try {
    VehicleEkf v(chains, VehicleTieOptions());
    ADD_FAILURE() << "wheels on no common axle accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tied to no other IMU"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace wheelins::ekf
