// The EKF's optional gyro axle-coupling states (issue 12 item 7;
// factors/error_state.h kNg, ekf/error_state_ekf.h): end to end on a
// simulated worst case (tests/data/coupling/strong_spin_coupling.yaml: the
// spin-axis column of the gyro non-orthogonality -0.2 / +0.15 deg, 29 rad/s
// of spin), the configuration keys, and the simulator key that gives N.
// Frames, signs, units: wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins {
namespace ekf {
namespace {

const std::string kDefinition =
    std::string(WHEELINS_TEST_DATA_DIR) + "/coupling/strong_spin_coupling.yaml";
// The coupling of the definition [deg]: N(y,x), N(z,x) (axle along IMU x).
constexpr double kTrueNyx = -0.2;
constexpr double kTrueNzx = 0.15;

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

struct RunResult {
  double heading_rms = 0.0;  // vehicle heading error [rad]
  ImuErrors errors;          // final
  int dim = 0;
};

// Vehicle heading RMS of the filter against the simulated truth.
RunResult RunFilter(const simulator::Dataset& d, const RunConfig& config, bool coupling) {
  EkfOptions options;
  options.estimate_gyro_axle_coupling = coupling;
  WheelInsFilter filter(config, options);
  const TruthSeries& truth = d.wheel.truth;
  const double rate = 1.0 / (truth[1].t - truth[0].t);
  double sum = 0.0;
  int n = 0;
  filter.SetEpochCallback([&](const WheelInsFilter& f) {
    const TrajectoryPoint v = f.Vehicle();
    const auto k = static_cast<std::size_t>(std::llround((v.t - truth.front().t) * rate));
    if (k >= truth.size() || std::abs(truth[k].t - v.t) > 1e-6) return;
    const double e = WrapPi(EulerFromQuat(v.q_n_x).z() - truth[k].rpy_vehicle.z());
    sum += e * e;
    ++n;
  });
  for (const ImuSample& s : d.wheel.samples) filter.AddImu(s);
  filter.Finish();
  RunResult r;
  r.heading_rms = n > 0 ? std::sqrt(sum / n) : 1e9;
  r.errors = filter.ekf().errors();
  r.dim = filter.ekf().layout().dim;
  return r;
}

// The generated run config of a simulation (true installation, class noise
// of the tactical grade for error-free classes, exact start, Earth rotation
// as in the data).
RunConfig GeneratedConfig(const simulator::SimulationConfig& sim, const simulator::Dataset& d,
                          const std::string& dir) {
  simulator::WriteDataset(sim, d, dir);
  return LoadRunConfig(dir + "/wheel_imu.yaml");
}

TEST(EkfAxleCoupling, StrongSpinCouplingIsEstimatedAndHeadingHolds) {
  simulator::SimulationConfig sim = simulator::LoadSimulationConfig(kDefinition);
  const simulator::Dataset d = simulator::Simulate(sim);
  const RunConfig config = GeneratedConfig(sim, d, TempPath("wheelins_test_coupling"));
  simulator::SimulationConfig exact = sim;
  exact.DisableErrors();
  const simulator::Dataset d0 = simulator::Simulate(exact);
  const RunConfig config0 = GeneratedConfig(exact, d0, TempPath("wheelins_test_coupling_exact"));

  const RunResult on = RunFilter(d, config, true);
  const RunResult off = RunFilter(d, config, false);
  const RunResult noise_free = RunFilter(d0, config0, true);
  EXPECT_EQ(on.dim, factors::kDimAxleCoupling);
  EXPECT_EQ(off.dim, factors::kFull);
  const double deg = kRadToDeg;
  // Measured: on 0.05 deg, off 7.6 deg (two consistency inflations of P),
  // noise-free 0.003 deg.
  EXPECT_LT(on.heading_rms * deg, 0.2) << "off " << off.heading_rms * deg;
  EXPECT_GT(off.heading_rms, 20.0 * on.heading_rms);
  EXPECT_LT(on.heading_rms, noise_free.heading_rms + 0.2 * kDegToRad);
  // The two elements themselves (the states are N(y,x), N(z,x) for an x axle).
  EXPECT_NEAR(on.errors.ng(1, 0) * deg, kTrueNyx, 0.03);
  EXPECT_NEAR(on.errors.ng(2, 0) * deg, kTrueNzx, 0.03);
  EXPECT_EQ(on.errors.ng(0, 1), 0.0) << "only the spin-axis column is estimated";
}

// The same worst case with the axle along IMU z, pointing left (C_w0_b
// maps b's z to the wheel's x): the states follow the axle.
TEST(EkfAxleCoupling, AxleAlongNegativeZOnALeftWheel) {
  simulator::SimulationConfig sim = simulator::LoadSimulationConfig(kDefinition);
  sim.wheel_side = simulator::WheelSide::kLeft;
  sim.wheel.axle = AxleDirection::kLeft;
  sim.wheel.C_w0_b = Ry(-0.5 * kPi);  // the nominal axle C_w0_b^T e_x = -e_z
  const Vec3 axle_b = sim.wheel.C_w0_b.transpose() * Vec3::UnitX();
  ASSERT_NEAR(axle_b.z(), -1.0, 1e-12);
  // The spin column of N is now column z: N(x,z), N(y,z).
  Mat3 N = Mat3::Zero();
  N(0, 2) = kTrueNyx * kDegToRad;
  N(1, 2) = kTrueNzx * kDegToRad;
  N(2, 0) = 0.05 * kDegToRad;
  sim.wheel_errors.gyro.nonorthogonality_value = N;
  const simulator::Dataset d = simulator::Simulate(sim);
  const RunConfig config = GeneratedConfig(sim, d, TempPath("wheelins_test_coupling_z"));
  const RunResult on = RunFilter(d, config, true);
  const RunResult off = RunFilter(d, config, false);
  EXPECT_LT(on.heading_rms * kRadToDeg, 0.2) << "off " << off.heading_rms * kRadToDeg;
  EXPECT_GT(off.heading_rms, 5.0 * on.heading_rms);
  EXPECT_NEAR(on.errors.ng(0, 2) * kRadToDeg, kTrueNyx, 0.03);
  EXPECT_NEAR(on.errors.ng(1, 2) * kRadToDeg, kTrueNzx, 0.03);
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

TEST(EkfAxleCoupling, ConfigKeys) {
  const EkfOptions d = ReadEkfOptions(ConfigReader::Load(WriteFile("wheelins_c0.yaml", "a: 1\n")).Child("ekf"));
  EXPECT_EQ(d.estimate_gyro_axle_coupling, kDefaultEstimateGyroAxleCoupling);
  EXPECT_NEAR(d.init_gyro_axle_coupling_std, kDefaultGyroAxleCouplingStd, 1e-18);
  const std::string on = WriteFile("wheelins_c1.yaml",
                                   "ekf:\n  estimate_gyro_axle_coupling: true\n"
                                   "  initial_std:\n    gyro_axle_coupling: 0.3\n");
  const ConfigReader root = ConfigReader::Load(on);
  const EkfOptions o = ReadEkfOptions(root.Child("ekf"));
  EXPECT_TRUE(o.estimate_gyro_axle_coupling);
  EXPECT_NEAR(o.init_gyro_axle_coupling_std, 0.3 * kDegToRad, 1e-15);
  EXPECT_NO_THROW(root.CheckNoUnknownKeys());
  // 15 states have no room for them: asking is an error naming the key;
  // the default is off there.
  const EkfOptions o15 = ReadEkfOptions(
      ConfigReader::Load(WriteFile("wheelins_c2.yaml", "ekf:\n  state_dim: 15\n")).Child("ekf"));
  EXPECT_FALSE(o15.estimate_gyro_axle_coupling);
  try {
    ReadEkfOptions(ConfigReader::Load(WriteFile("wheelins_c3.yaml",
                                                "ekf:\n  state_dim: 15\n"
                                                "  estimate_gyro_axle_coupling: true\n"))
                       .Child("ekf"));
    FAIL() << "coupling with 15 states must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ekf.estimate_gyro_axle_coupling"), std::string::npos)
        << e.what();
  }
}

TEST(SimulatorNonOrthogonality, GivenMatrixIsRealisedAndChecked) {
  const simulator::SimulationConfig sim = simulator::LoadSimulationConfig(kDefinition);
  ASSERT_TRUE(sim.wheel_errors.gyro.nonorthogonality_value.has_value());
  EXPECT_NEAR((*sim.wheel_errors.gyro.nonorthogonality_value)(1, 0), kTrueNyx * kDegToRad, 1e-15);
  const simulator::ImuErrorModel model(sim.wheel_errors, 1, 0);
  EXPECT_NEAR(model.gyro().current().nonorthogonality(2, 0), kTrueNzx * kDegToRad, 1e-15);
  // A diagonal entry is a scale factor: refused, naming the key.
  std::ifstream in(kDefinition);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "[[0, 0.05";
  text.replace(text.find(from), from.size(), "[[0.1, 0.05");
  const std::string bad = WriteFile("wheelins_bad_nonorth.yaml", text);
  try {
    simulator::LoadSimulationConfig(bad);
    FAIL() << "a non-zero diagonal must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gyro_nonorthogonality"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
