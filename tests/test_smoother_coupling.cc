// The smoothers with the front end's gyro axle-coupling states (issue 20:
// the several-wheel ties need them; docs/smoother.md "Gyro non-orthogonality
// (held)"): the batch holds the spin-axis column of N at the front end's
// final estimate (Node::ng, BatchSmoother::held_ng) and keeps the heading on
// a simulated worst case (tests/data/coupling/strong_spin_coupling.yaml: N(y,x)
// = -0.2 deg, N(z,x) = +0.15 deg, 29 rad/s of spin), where the batch with
// N = 0 loses it.
// Frames, signs, units: wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "wheelins/core/config.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/ekf/navigator.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"
#include "wheelins/smoother/batch_smoother.h"

namespace wheelins {
namespace smoother {
namespace {

const std::string kDefinition =
    std::string(WHEELINS_TEST_DATA_DIR) + "/coupling/strong_spin_coupling.yaml";
constexpr double kTrueNyx = -0.2;  // [deg], the definition's (axle along IMU x)
constexpr double kTrueNzx = 0.15;

struct BatchResult {
  double heading_rms = 0.0;  // [rad] vehicle heading against the truth
  Mat3 held_ng = Mat3::Zero();
};

BatchResult RunBatch(const simulator::Dataset& d, const RunConfig& run, bool coupling) {
  ekf::EkfOptions eo;
  eo.estimate_gyro_axle_coupling = coupling;
  const ImuData imu = ReadImu(run.imu);
  BatchSmoother s(run, eo, SmootherOptions());
  s.Build(imu);
  s.Solve();
  const TruthSeries& truth = d.wheel.truth;
  const double rate = 1.0 / (truth[1].t - truth[0].t);
  double sum = 0.0;
  int n = 0;
  s.Epochs([&](const estimation::OutputEpoch& e) {
    const auto k = static_cast<std::size_t>(std::llround((e.vehicle.t - truth.front().t) * rate));
    if (k >= truth.size() || std::abs(truth[k].t - e.vehicle.t) > 1e-6) return;
    const double err = WrapPi(EulerFromQuat(e.vehicle.q_n_x).z() - truth[k].rpy_vehicle.z());
    sum += err * err;
    ++n;
  });
  BatchResult r;
  r.heading_rms = n > 0 ? std::sqrt(sum / n) : 1e9;
  r.held_ng = s.held_ng();
  return r;
}

TEST(SmootherAxleCoupling, BatchHoldsTheFrontEndsEstimateAndKeepsTheHeading) {
  const simulator::SimulationConfig sim = simulator::LoadSimulationConfig(kDefinition);
  const simulator::Dataset d = simulator::Simulate(sim);
  const std::string dir =
      (std::filesystem::temp_directory_path() / "wheelins_test_smoother_coupling").string();
  simulator::WriteDataset(sim, d, dir);
  const RunConfig run = LoadRunConfig(dir + "/wheel_imu.yaml");

  const BatchResult on = RunBatch(d, run, true);
  const BatchResult off = RunBatch(d, run, false);
  const double deg = kRadToDeg;
  std::printf("batch heading RMS: held N %.3f deg, N = 0 %.3f deg\n", on.heading_rms * deg,
              off.heading_rms * deg);
  // The EKF with the states: 0.05 deg, without: 7.6 deg (test_ekf_coupling).
  EXPECT_LT(on.heading_rms * deg, 0.2);
  EXPECT_GT(off.heading_rms, 5.0 * on.heading_rms);
  EXPECT_NEAR(on.held_ng(1, 0) * deg, kTrueNyx, 0.03);
  EXPECT_NEAR(on.held_ng(2, 0) * deg, kTrueNzx, 0.03);
  EXPECT_TRUE(off.held_ng.isZero(0.0)) << "without the states nothing is held";
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
