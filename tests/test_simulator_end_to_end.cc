// End-to-end acceptance checks of the simulator (issue 3, "Done when"):
//  - with every error off, the strapdown mechanization of wheelins_core over
//    the simulated Wheel-IMU and body IMU of the full robot route reproduces
//    the truth to within 0.1 % of the distance travelled (simulator and
//    mechanization share conventions.h);
//  - with zero lever arm and mounting angles the wheel speed from the gyro
//    (WheelInstallation::WheelSpeed) equals the true speed to 1e-6 relative,
//    on a left and on a right wheel;
//  - batch statistics and the Allan deviation of the generated white noise
//    match the configured ARW and VRW within 10 %;
//  - the same seed gives byte-identical files; the configs written with the
//    data are read back by wheelins::LoadRunConfig with the true values.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "wheelins/core/config.h"
#include "wheelins/core/io.h"
#include "wheelins/core/mechanization.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "support/simulated_mechanization.h"

namespace wheelins::simulator {
namespace {

const std::string kRobot = std::string(WHEELINS_SOURCE_DIR) + "/data/robot-track1/simulation.yaml";
const std::string kSmoke = std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml";
constexpr double kMaxDriftFraction = 1e-3;   // 0.1 % of the distance travelled
constexpr double kWheelSpeedRelTol = 1e-6;
constexpr double kNoiseRelTol = 0.10;

using test::DriftResult;
using test::RunMechanization;

class RobotRouteExact : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    config_ = new SimulationConfig(LoadSimulationConfig(kRobot));
    config_->DisableErrors();
    dataset_ = new Dataset(Simulate(*config_));
    motion_ = new VehicleMotion(BuildMotion(*config_));
  }
  static void TearDownTestSuite() {
    delete config_;
    delete dataset_;
    delete motion_;
  }
  static SimulationConfig* config_;
  static Dataset* dataset_;
  static VehicleMotion* motion_;
};
SimulationConfig* RobotRouteExact::config_ = nullptr;
Dataset* RobotRouteExact::dataset_ = nullptr;
VehicleMotion* RobotRouteExact::motion_ = nullptr;

TEST_F(RobotRouteExact, WheelImuMechanizationReproducesTruth) {
  const Dataset& d = *dataset_;
  EXPECT_GT(d.distance, 1200.0);  // the whole route (README: about 1.27 km)
  const DriftResult r = RunMechanization(d.wheel, *motion_, config_->gravity);
  RecordProperty("max_horizontal_m", std::to_string(r.max_horizontal));
  std::printf("robot-track1 Wheel-IMU, errors off: %.1f m, %zu samples: max horizontal error "
              "%.4f m (%.5f %% of the distance), max 3-D %.4f m, final %.4f m, max heading %.5f deg\n",
              d.distance, d.wheel.samples.size(), r.max_horizontal,
              100.0 * r.max_horizontal / d.distance, r.max_3d, r.final_horizontal, r.max_heading_deg);
  EXPECT_LT(r.max_horizontal, kMaxDriftFraction * d.distance);
  EXPECT_LT(r.max_3d, kMaxDriftFraction * d.distance);
}

TEST_F(RobotRouteExact, BodyImuMechanizationReproducesTruth) {
  const Dataset& d = *dataset_;
  ASSERT_TRUE(d.body.has_value());
  const DriftResult r = RunMechanization(*d.body, *motion_, config_->gravity);
  std::printf("robot-track1 body IMU, errors off: max horizontal error %.4f m (%.5f %%), "
              "max 3-D %.4f m, final %.4f m, max heading %.5f deg\n",
              r.max_horizontal, 100.0 * r.max_horizontal / d.distance, r.max_3d, r.final_horizontal,
              r.max_heading_deg);
  EXPECT_LT(r.max_horizontal, kMaxDriftFraction * d.distance);
  EXPECT_LT(r.max_3d, kMaxDriftFraction * d.distance);
}

// The wheel centre's velocity in v is [v, 0, 0] exactly when the NHC
// offsets are off, and breaks the NHC a little (cm/s) when they are on.
double MaxNhcVelocity(const TruthSeries& truth) {
  double m = 0.0;
  for (const TruthRecord& r : truth) {
    const Vec3 v_v = EulerToMatrix<double>(r.rpy_vehicle).transpose() * r.v_wheel_n;
    m = std::max(m, v_v.tail<2>().cwiseAbs().maxCoeff());
  }
  return m;
}

TEST_F(RobotRouteExact, NonHolonomicConstraintHoldsWithoutOffsets) {
  EXPECT_LT(MaxNhcVelocity(dataset_->wheel.truth), 1e-9);
  SimulationConfig c = LoadSimulationConfig(kSmoke);  // nhc offsets of a few mm
  const double with_offsets = MaxNhcVelocity(Simulate(c).wheel.truth);
  std::printf("smoke: max lateral/vertical wheel-centre velocity %.4f m/s\n", with_offsets);
  EXPECT_GT(with_offsets, 1e-3);
  EXPECT_LT(with_offsets, 0.05);
}

TEST_F(RobotRouteExact, RouteFollowsTheKmlPolyline) {
  // Every KML point (scaled as the route is) lies close to the simulated path.
  const auto ne = LonLatToNorthEast(ReadKmlLineString(config_->route.kml_path));
  double polyline = 0.0;
  for (std::size_t i = 1; i < ne.size(); ++i) polyline += (ne[i] - ne[i - 1]).norm();
  const double scale = dataset_->distance / polyline;
  std::vector<Eigen::Vector2d> path;
  constexpr double kStep = 0.1;  // [m]
  for (double s = 0.0; s <= dataset_->distance; s += kStep) {
    path.push_back(motion_->route().Position(s).head<2>());
  }
  double max_dev = 0.0, sum2 = 0.0;
  for (const auto& p : ne) {
    double best = 1e9;
    for (const auto& q : path) best = std::min(best, (scale * p - q).squaredNorm());
    max_dev = std::max(max_dev, std::sqrt(best));
    sum2 += best;
  }
  const double rms = std::sqrt(sum2 / ne.size());
  std::printf("robot-track1 route vs KML: RMS %.3f m, max %.3f m over %zu points\n", rms, max_dev,
              ne.size());
  EXPECT_LT(rms, 0.5);
  EXPECT_LT(max_dev, 4.0);  // the tightest turns are smoothed (smoothing_sigma)
}

// ---------------------------------------------------------------------------
SimulationConfig SmokeExact() {
  SimulationConfig c = LoadSimulationConfig(kSmoke);
  c.DisableErrors();
  return c;
}

TEST(WheelSpeed, FromTheGyroEqualsTheTrueSpeed) {
  struct Case {
    WheelSide side;
    AxleDirection axle;
    Mat3 C_w0_b;
  };
  const Case cases[] = {
      {WheelSide::kLeft, AxleDirection::kLeft, Mat3::Identity()},
      {WheelSide::kRight, AxleDirection::kRight, Mat3::Identity()},
      {WheelSide::kLeft, AxleDirection::kRight, Mat3::Identity()},
      {WheelSide::kRight, AxleDirection::kLeft, Ry(kPi / 2.0)},  // axle along IMU z (WID layout)
  };
  for (const Case& cs : cases) {
    SimulationConfig c = SmokeExact();
    c.route.hill_start.clear();  // flat: no pitch rate about the axle
    c.route.hill_length.clear();
    c.route.hill_pitch.clear();
    c.wheel_side = cs.side;
    c.wheel.axle = cs.axle;
    c.wheel.C_w0_b = cs.C_w0_b;
    c.wheel.mount_pitch = c.wheel.mount_heading = 0.0;
    c.wheel.lever_arm_b.setZero();
    c.body_enabled = false;
    const Dataset d = Simulate(c);
    double max_rel = 0.0;
    int moving = 0;
    for (std::size_t k = 1; k < d.wheel.samples.size(); ++k) {
      const double ds = d.wheel.truth[k].distance - d.wheel.truth[k - 1].distance;
      const double dt = d.wheel.samples[k].dt;
      if (ds / dt < 0.05) continue;  // standing or nearly
      ++moving;
      const double v_gyro = c.wheel.WheelSpeed(d.wheel.samples[k].gyro);
      max_rel = std::max(max_rel, std::abs(v_gyro * dt - ds) / ds);
    }
    EXPECT_GT(moving, 5000);
    EXPECT_LT(max_rel, kWheelSpeedRelTol);
    std::printf("wheel speed from gyro (side %s, axle %s): max relative error %.2e over %d samples\n",
                cs.side == WheelSide::kLeft ? "left" : "right",
                cs.axle == AxleDirection::kLeft ? "left" : "right", max_rel, moving);
  }
}

TEST(WheelSpeed, SlipMakesTheWheelSpinFasterWhenAccelerating) {
  SimulationConfig c = SmokeExact();
  c.slip_gain = 0.05;
  c.body_enabled = false;
  const Dataset d = Simulate(c);
  double max_rel = 0.0;
  for (std::size_t k = 1; k < d.wheel.samples.size(); ++k) {
    const double ds = d.wheel.truth[k].distance - d.wheel.truth[k - 1].distance;
    if (ds / d.wheel.samples[k].dt < 0.3) continue;
    max_rel = std::max(max_rel, std::abs(c.wheel.WheelSpeed(d.wheel.samples[k].gyro) *
                                         d.wheel.samples[k].dt / ds - 1.0));
  }
  // slip = k a / g with |a| <= max_accel (plus the hill's pitch rate about the axle).
  EXPECT_GT(max_rel, 0.5 * c.slip_gain * c.speed.max_accel / c.gravity);
  EXPECT_LT(max_rel, 0.05);
}

// Overlapping Allan variance of a rate series at cluster size m.
double AllanVariance(const std::vector<double>& y, std::size_t m) {
  std::vector<double> c(y.size() + 1, 0.0);  // cumulative sums
  for (std::size_t i = 0; i < y.size(); ++i) c[i + 1] = c[i] + y[i];
  double acc = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 * m <= y.size(); ++i) {
    const double a = (c[i + m] - c[i]) / m;
    const double b = (c[i + 2 * m] - c[i + m]) / m;
    acc += (b - a) * (b - a);
    ++n;
  }
  return acc / (2.0 * n);
}

TEST(Noise, WhiteNoiseMatchesArwAndVrw) {
  SimulationConfig exact = SmokeExact();
  SimulationConfig noisy = exact;
  const ImuErrorSpec mems = ImuErrorSpec::Mems();
  noisy.wheel_errors.gyro.white_noise = mems.gyro.white_noise;
  noisy.wheel_errors.accel.white_noise = mems.accel.white_noise;
  SimulationOptions opt;
  opt.keep_truth = false;
  const Dataset a = Simulate(exact, opt), b = Simulate(noisy, opt);
  ASSERT_EQ(a.wheel.samples.size(), b.wheel.samples.size());
  const double dt = 1.0 / exact.imu_rate;
  constexpr std::size_t kAllanCluster = 20;  // tau = 0.1 s at 200 Hz
  const double tau = kAllanCluster * dt;
  for (int sensor = 0; sensor < 2; ++sensor) {
    const double density = sensor == 0 ? mems.gyro.white_noise : mems.accel.white_noise;
    double s2 = 0.0;
    std::size_t n = 0;
    double avar = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> e;
      for (std::size_t k = 0; k < a.wheel.samples.size(); ++k) {
        const Vec3 d = sensor == 0 ? Vec3(b.wheel.samples[k].gyro - a.wheel.samples[k].gyro)
                                   : Vec3(b.wheel.samples[k].accel - a.wheel.samples[k].accel);
        e.push_back(d[axis]);
        s2 += d[axis] * d[axis];
        ++n;
      }
      avar += AllanVariance(e, kAllanCluster) / 3.0;
    }
    const double batch = std::sqrt(s2 / n * dt);     // density from the sample std
    const double allan = std::sqrt(avar * tau);      // white noise: AVAR(tau) = N^2 / tau
    std::printf("%s white noise: configured %.4e, batch %.4e (%+.2f %%), Allan(0.1 s) %.4e (%+.2f %%)\n",
                sensor == 0 ? "gyro (ARW, rad/sqrt(s))" : "accel (VRW, m/s/sqrt(s))", density, batch,
                100.0 * (batch / density - 1.0), allan, 100.0 * (allan / density - 1.0));
    EXPECT_NEAR(batch, density, kNoiseRelTol * density);
    EXPECT_NEAR(allan, density, kNoiseRelTol * density);
  }
}

// ---------------------------------------------------------------------------
std::string ReadAll(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

TEST(Determinism, SameSeedGivesIdenticalFiles) {
  const SimulationConfig c = LoadSimulationConfig(kSmoke);
  const auto root = std::filesystem::temp_directory_path() / "wheelins_sim_determinism";
  std::filesystem::remove_all(root);
  const WrittenFiles f1 = WriteDataset(c, Simulate(c), (root / "a").string());
  const WrittenFiles f2 = WriteDataset(c, Simulate(c), (root / "b").string());
  SimulationConfig other = c;
  other.seed = c.seed + 1;
  const WrittenFiles f3 = WriteDataset(other, Simulate(other), (root / "c").string());
  ASSERT_EQ(f1.paths.size(), f2.paths.size());
  ASSERT_GE(f1.paths.size(), 8u);
  for (std::size_t i = 0; i < f1.paths.size(); ++i) {
    EXPECT_EQ(ReadAll(f1.paths[i]), ReadAll(f2.paths[i])) << f1.paths[i];
  }
  EXPECT_NE(ReadAll((root / "a" / "wheel_imu.bin").string()), ReadAll((root / "c" / "wheel_imu.bin").string()));
  EXPECT_NE(ReadAll((root / "a" / "odometer.bin").string()), ReadAll((root / "c" / "odometer.bin").string()));
}

TEST(Writer, ConfigsAndDataReadBackWithTheTrueValues) {
  const SimulationConfig c = LoadSimulationConfig(kSmoke);
  const Dataset d = Simulate(c);
  const auto dir = std::filesystem::temp_directory_path() / "wheelins_sim_writer";
  std::filesystem::remove_all(dir);
  WriteDataset(c, d, dir.string());

  const RunConfig native = LoadRunConfig((dir / "wheel_imu.yaml").string());
  const WheelInstallation& w = native.installation;
  EXPECT_LT((w.C_w0_b - c.wheel.C_w0_b).norm(), 1e-12);
  EXPECT_NEAR(w.mount_pitch, c.wheel.mount_pitch, 1e-12);
  EXPECT_NEAR(w.mount_heading, c.wheel.mount_heading, 1e-12);
  EXPECT_LT((w.lever_arm_b - c.wheel.lever_arm_b).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(w.wheel_radius, c.wheel.wheel_radius);
  EXPECT_EQ(w.axle, c.wheel.axle);
  EXPECT_NEAR(native.imu_noise.arw, c.wheel_errors.gyro.white_noise, 1e-12);
  ASSERT_TRUE(native.initial.attitude_rpy.has_value());
  EXPECT_LT((*native.initial.attitude_rpy - d.wheel.truth.front().rpy_imu).norm(), 1e-9);
  // The static period ends at the last truth record at which the wheel
  // centre has not moved at all: a 0.1 mm threshold put 95 ms of the ramp
  // (and -18 deg/h of axle rate) into the alignment's gyro bias.
  const double t_static_end = d.wheel.truth.front().t + native.initial.static_duration;
  ASSERT_GT(native.initial.static_duration, 0.0);
  std::size_t moved = 0;
  while (moved < d.wheel.truth.size() && d.wheel.truth[moved].distance == 0.0) ++moved;
  ASSERT_LT(moved, d.wheel.truth.size());
  ASSERT_GT(moved, 0u);
  EXPECT_NEAR(t_static_end, d.wheel.truth[moved - 1].t, 1e-6);
  EXPECT_LT(t_static_end, d.wheel.truth[moved].t);

  const RunConfig original = LoadRunConfig((dir / "wheelins_original.yaml").string());
  EXPECT_TRUE(original.original_layout);
  EXPECT_NEAR(original.installation.mount_pitch, c.wheel.mount_pitch, 1e-12);
  EXPECT_NEAR(original.installation.mount_heading, c.wheel.mount_heading, 1e-12);
  EXPECT_LT((original.installation.lever_arm_b - c.wheel.lever_arm_b).norm(), 1e-12);
  EXPECT_NEAR(original.imu_noise.vrw, c.wheel_errors.accel.white_noise, 1e-12);

  const RunConfig body = LoadRunConfig((dir / "body_imu.yaml").string());
  EXPECT_LT((body.body.C_v_b - c.body.C_v_b).norm(), 1e-12);
  EXPECT_LT((body.body.lever_arm_b - c.body.lever_arm_b).norm(), 1e-12);
  EXPECT_FALSE(body.odometer_path.empty());

  const ImuData imu = ReadImu(native.imu);
  ASSERT_EQ(imu.samples.size(), d.wheel.samples.size());
  EXPECT_EQ(imu.samples.back().gyro, d.wheel.samples.back().gyro);
  const TruthSeries truth = ReadTruth((dir / "truth.txt").string());
  ASSERT_FALSE(truth.empty());
  EXPECT_NEAR(truth.back().distance, d.wheel.truth[(truth.size() - 1) * d.wheel.samples.size() /
                                                   d.wheel.samples.size()].distance, 1e-5);
  const OdoSeries odo = ReadOdometer((dir / "odometer.bin").string());
  EXPECT_NEAR(odo.size(), d.duration * c.odometer.rate, 1.0);
}

}  // namespace
}  // namespace wheelins::simulator
