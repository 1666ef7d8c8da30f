// Several wheel IMUs on one vehicle (issue 20 item 1; docs/datasets.md
// "Several wheel IMUs"), on the smoke route with four wheels (the front ones
// steered, tests/data/vehicle_four_wheels.yaml):
//  - every wheel centre's truth is the v origin's plus C_n_v p^v (1e-9 m);
//    a steered wheel's centre has no side slip in its own frame;
//  - (rear-left speed - rear-right speed) / track width = the vehicle's yaw
//    rate omega_nv^v_z, from the truth velocities and from the wheel spin;
//  - with every error off, the mechanization of each wheel IMU's samples
//    reproduces its truth (0.1 % of the distance), the steered ones too;
//  - a rear wheel's rolled distance on a flat route is s - y (psi - psi0);
//    a steered wheel on a circle has the Ackermann angle;
//  - the same seed gives byte-identical files, and dropping wheels leaves the
//    remaining wheel's files byte-identical;
//  - vehicle.yaml lists the wheels and the body in the issue-20 schema, and
//    each <wheel>/wheel_imu.yaml is an ordinary run config;
//  - bad keys are named (file, key);
//  - wheelins_run runs each wheel's config with an error close to the
//    single-wheel smoke dataset's.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>

#include "support/run_program.h"
#include "support/simulated_mechanization.h"
#include "support/test_temp_path.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/wheel_track.h"

namespace wheelins::simulator {
namespace {

const std::string kFourWheels = std::string(WHEELINS_TEST_DATA_DIR) + "/vehicle_four_wheels.yaml";
const std::string kSmoke = std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml";
const std::string kRobotTwoWheels =
    std::string(WHEELINS_SOURCE_DIR) + "/data/robot2w-track1/simulation.yaml";
constexpr double kRigidTol = 1e-9;           // [m], [m/s], [rad/s]
constexpr double kMaxDriftFraction = 1e-3;   // 0.1 % of the distance
constexpr double kMinYawRate = 0.1;          // [rad/s]: the figure-eight turns
constexpr double kMinSteerDeg = 2.0;         // the front wheels do steer
constexpr double kRolledDistanceTol = 1e-8;  // of the distance (the table's quadrature accumulates)
constexpr double kIrregularStep = 0.0731;    // [m], not a multiple of the table step
constexpr int kRearLeft = 0, kRearRight = 1; // indices into wheel_imus (kWheelNames order)
// A single-wheel EKF run of one wheel of the vehicle has other random draws
// than the single-wheel dataset's wheel: its error is within this factor.
constexpr double kEkfErrorFactor = 4.0;
constexpr double kMaxEkfErrorFraction = 0.01;  // 1 % of the distance

// The four-wheel definition with every error off, simulated once per process.
struct FourWheelsExact {
  SimulationConfig config;
  Dataset dataset;
  VehicleMotion motion;
  static const FourWheelsExact& Get() {
    static const FourWheelsExact instance;
    return instance;
  }

 private:
  static SimulationConfig Exact() {
    SimulationConfig c = LoadSimulationConfig(kFourWheels);
    c.DisableErrors();
    return c;
  }
  FourWheelsExact() : config(Exact()), dataset(Simulate(config)), motion(BuildMotion(config)) {}
};

TEST(FourWheelsExact, WheelCentresAreRigidOnTheVehicle) {
  const FourWheelsExact& x = FourWheelsExact::Get();
  const Dataset& d = x.dataset;
  ASSERT_EQ(x.config.wheel_imus.size(), 4u);
  ASSERT_EQ(d.wheels.size(), 4u);
  ASSERT_FALSE(d.vehicle_truth.empty());
  for (std::size_t i = 0; i < d.wheels.size(); ++i) {
    const WheelImuSpec& spec = x.config.wheel_imus[i];
    const TruthSeries& wt = d.wheels[i].truth;
    ASSERT_EQ(wt.size(), d.vehicle_truth.size()) << spec.name;
    double max_position = 0.0, max_side_slip = 0.0, max_steer = 0.0;
    for (std::size_t k = 0; k < wt.size(); ++k) {
      const TruthRecord& v = d.vehicle_truth[k];
      const Mat3 C_n_v = EulerToMatrix<double>(v.rpy_vehicle);
      max_position = std::max(max_position, (wt[k].p_wheel_n - v.p_wheel_n - C_n_v * spec.position_v).norm());
      // The wheel's own frame (turned by the steering): no side slip.
      const Mat3 C_n_w = EulerToMatrix<double>(wt[k].rpy_vehicle);
      max_side_slip = std::max(max_side_slip, std::abs((C_n_w.transpose() * wt[k].v_wheel_n).y()));
      max_steer = std::max(max_steer, std::abs(WrapPi(wt[k].rpy_vehicle.z() - v.rpy_vehicle.z())));
    }
    EXPECT_LT(max_position, kRigidTol) << spec.name;
    EXPECT_LT(max_side_slip, kRigidTol) << spec.name;
    if (spec.steered) {
      EXPECT_GT(max_steer * kRadToDeg, kMinSteerDeg) << spec.name;
    } else {
      EXPECT_EQ(max_steer, 0.0) << spec.name;
    }
  }
}

TEST(FourWheelsExact, RearWheelSpeedDifferenceOverTheTrackIsTheYawRate) {
  const FourWheelsExact& x = FourWheelsExact::Get();
  const Dataset& d = x.dataset;
  const SimulatedImu& left = d.wheels[kRearLeft];
  const SimulatedImu& right = d.wheels[kRearRight];
  ASSERT_EQ(x.config.wheel_imus[kRearLeft].name, "rear_left");
  ASSERT_EQ(x.config.wheel_imus[kRearRight].name, "rear_right");
  // Rolling speed from the spin: alpha_dot = AxleSign v / r (no slip here).
  auto spin_speed = [&x](const ImuMount& m, const VehicleState& vs) {
    return EvaluateImu(vs, m, x.config.gravity).wheel_rate * m.wheel_radius / AxleSign(m.axle);
  };
  double max_truth = 0.0, max_spin = 0.0, max_yaw = 0.0;
  for (std::size_t k = 0; k < left.truth.size(); ++k) {
    const VehicleState vs = x.motion.Evaluate(left.truth[k].t, true);
    const Mat3 C_v_n = vs.C_n_v.transpose();
    const double yaw = vs.omega_nv_v.z();
    const double u_truth = (C_v_n * (left.truth[k].v_wheel_n - right.truth[k].v_wheel_n)).x();
    const double u_spin = spin_speed(left.mount, vs) - spin_speed(right.mount, vs);
    max_truth = std::max(max_truth, std::abs(u_truth / x.config.track_width - yaw));
    max_spin = std::max(max_spin, std::abs(u_spin / x.config.track_width - yaw));
    max_yaw = std::max(max_yaw, std::abs(yaw));
  }
  EXPECT_GT(max_yaw, kMinYawRate);
  EXPECT_LT(max_truth, kRigidTol);
  EXPECT_LT(max_spin, kRigidTol);
}

TEST(FourWheelsExact, MechanizationOfEveryWheelReproducesItsTruth) {
  const FourWheelsExact& x = FourWheelsExact::Get();
  const Dataset& d = x.dataset;
  for (std::size_t i = 0; i < d.wheels.size(); ++i) {
    const test::DriftResult r = test::RunMechanization(d.wheels[i], x.motion, x.config.gravity);
    std::printf("%s, errors off: max horizontal %.5f m, max 3-D %.5f m, max heading %.5f deg\n",
                x.config.wheel_imus[i].name.c_str(), r.max_horizontal, r.max_3d, r.max_heading_deg);
    EXPECT_LT(r.max_3d, kMaxDriftFraction * d.distance) << x.config.wheel_imus[i].name;
  }
  ASSERT_TRUE(d.body.has_value());
  EXPECT_LT(test::RunMechanization(*d.body, x.motion, x.config.gravity).max_3d,
            kMaxDriftFraction * d.distance);
}

// ---------------------------------------------------------------------------
// The rolled distance of a wheel at (0, y, 0) on a flat route is
// S = s - y (psi(s) - psi(0)) (dS/ds = 1 - y psi'): on the robot's KML route
// (a heading spline with a knot every 0.25 m), between and on the table nodes,
// to 1e-8 of the distance (measured: 1.9e-6 m at y = 0.165 m, 9.4e-6 m at
// 0.8 m over 1288 m, the quadrature of the table across the spline's knots).
TEST(WheelTrack, RolledDistanceOnAFlatRouteIsSMinusYPsi) {
  const VehicleMotion motion = BuildMotion(LoadSimulationConfig(kRobotTwoWheels));
  const Route& route = motion.route();
  const double length = motion.speed().distance();
  for (const double y : {-0.165, 0.165, 0.8}) {
    const WheelTrack track(route, Vec3(0.0, y, 0.0), false, length);
    double max_error = 0.0;
    for (double s = 0.0; s < length; s += kIrregularStep) {
      const double exact = s - y * (route.Heading(s).f - route.Heading(0.0).f);
      max_error = std::max(max_error, std::abs(track.Evaluate(s).distance - exact));
    }
    std::printf("y = %.3f m: max |S - (s - y dpsi)| = %.3g m over %.0f m\n", y, max_error, length);
    EXPECT_LT(max_error, kRolledDistanceTol * length) << y;
  }
}

// A steered front wheel on a flat circle of curvature kappa: the bicycle /
// Ackermann angle delta = atan(L kappa / (1 - y kappa)) and the rolling rate
// |w| = hypot(1 - y kappa, L kappa).
TEST(WheelTrack, SteeredWheelOnACircleHasTheAckermannAngle) {
  constexpr double kRadius = 10.0, kLeadIn = 5.0, kTransition = 5.0, kWheelbase = 2.8;
  const double kappa = 1.0 / kRadius;
  Route route = RouteFromSegments({{kLeadIn, 0.0, 0.0}, {kTransition, 0.0, kappa}},
                                  {{2.0 * kPi * kRadius, kappa, kappa}}, 0.0);
  const double length = kLeadIn + kTransition + 2.0 * kPi * kRadius;
  route.Prepare(length + 1.0);
  for (const double y : {-0.8, 0.8}) {
    const WheelTrack track(route, Vec3(kWheelbase, y, 0.0), true, length);
    for (double s = kLeadIn + kTransition + 1.0; s < length; s += 1.0) {
      const WheelTrackState st = track.Evaluate(s);
      EXPECT_NEAR(st.steer, std::atan(kWheelbase * kappa / (1.0 - y * kappa)), kRigidTol) << s;
      EXPECT_NEAR(st.rate, std::hypot(1.0 - y * kappa, kWheelbase * kappa), kRigidTol) << s;
      EXPECT_NEAR(st.steer_d1, 0.0, kRigidTol) << s;
      EXPECT_NEAR(st.rate_d1, 0.0, kRigidTol) << s;
    }
  }
}

// ---------------------------------------------------------------------------
std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

TEST(VehicleDeterminism, SameSeedSameFilesAndOtherWheelsDoNotChangeAWheel) {
  const SimulationConfig c = LoadSimulationConfig(kFourWheels);
  const std::filesystem::path root = test::TestTempPath("determinism");
  std::filesystem::remove_all(root);
  const WrittenFiles f1 = WriteDataset(c, Simulate(c), (root / "a").string());
  const WrittenFiles f2 = WriteDataset(c, Simulate(c), (root / "b").string());
  ASSERT_EQ(f1.paths.size(), f2.paths.size());
  for (std::size_t i = 0; i < f1.paths.size(); ++i) {
    EXPECT_EQ(ReadAll(f1.paths[i]), ReadAll(f2.paths[i])) << f1.paths[i];
  }
  // The rear right wheel alone: its files are those of the four-wheel run.
  SimulationConfig one = c;
  one.wheel_imus.erase(std::remove_if(one.wheel_imus.begin(), one.wheel_imus.end(),
                                      [](const WheelImuSpec& w) { return w.name != "rear_right"; }),
                       one.wheel_imus.end());
  ASSERT_EQ(one.wheel_imus.size(), 1u);
  WriteDataset(one, Simulate(one), (root / "c").string());
  for (const char* f : {"wheel_imu.bin", "truth.txt", "sensor_truth.yaml"}) {
    EXPECT_EQ(ReadAll(root / "a" / "rear_right" / f), ReadAll(root / "c" / "rear_right" / f)) << f;
  }
  EXPECT_FALSE(std::filesystem::exists(root / "c" / "rear_left"));
  // The wheels draw independent errors.
  EXPECT_NE(ReadAll(root / "a" / "rear_left" / "wheel_imu.bin"),
            ReadAll(root / "a" / "rear_right" / "wheel_imu.bin"));
  std::filesystem::remove_all(root);
}

TEST(VehicleWriter, VehicleYamlListsTheWheelsAndEachWheelHasARunConfig) {
  const SimulationConfig c = LoadSimulationConfig(kFourWheels);
  const std::filesystem::path dir = test::TestTempPath("writer");
  std::filesystem::remove_all(dir);
  WriteDataset(c, Simulate(c), dir.string());
  const YAML::Node v = YAML::LoadFile((dir / "vehicle.yaml").string());
  EXPECT_DOUBLE_EQ(v["vehicle"]["track_width"].as<double>(), c.track_width);
  EXPECT_DOUBLE_EQ(v["vehicle"]["wheelbase"].as<double>(), c.wheelbase);
  const YAML::Node imus = v["imus"];
  ASSERT_TRUE(imus.IsSequence());
  ASSERT_EQ(imus.size(), c.wheel_imus.size() + 1);  // and the body IMU
  for (std::size_t i = 0; i < c.wheel_imus.size(); ++i) {
    const WheelImuSpec& w = c.wheel_imus[i];
    EXPECT_EQ(imus[i]["name"].as<std::string>(), w.name);
    EXPECT_EQ(imus[i]["wheel"].as<std::string>(), w.name);
    const std::filesystem::path config = dir / imus[i]["config"].as<std::string>();
    const RunConfig run = LoadRunConfig(config.string());
    EXPECT_EQ(run.installation.axle, w.installation.axle) << w.name;
    EXPECT_DOUBLE_EQ(run.installation.wheel_radius, w.installation.wheel_radius) << w.name;
    EXPECT_TRUE(std::filesystem::exists(run.truth_path)) << run.truth_path;
    EXPECT_TRUE(std::filesystem::exists(dir / w.name / "sensor_truth.yaml"));
  }
  EXPECT_EQ(imus[c.wheel_imus.size()]["wheel"].as<std::string>(), "body");
  EXPECT_TRUE(std::filesystem::exists(dir / imus[c.wheel_imus.size()]["config"].as<std::string>()));
  EXPECT_TRUE(std::filesystem::exists(dir / v["truth"]["path"].as<std::string>()));
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(v["gnss"]["lever_arm"][j].as<double>(), c.gnss.lever_arm_v[j]);
  }
  // vehicle_truth.txt: the v origin, read back as a wheelins truth file.
  EXPECT_FALSE(ReadTruth((dir / "vehicle_truth.txt").string()).empty());
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------
// A variant of the four-wheel definition: `from` replaced by `to` (once).
std::string Variant(const std::string& from, const std::string& to) {
  std::string text = ReadAll(kFourWheels);
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const std::string path = test::TestTempPath("definition.yaml");
  std::ofstream(path) << text;
  return path;
}

// Loading `path` throws an InputError naming the file and `key`.
void ExpectNamedError(const std::string& path, const std::string& key) {
  try {
    LoadSimulationConfig(path);
    ADD_FAILURE() << "no error for " << key;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(std::filesystem::path(path).filename().string()), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
  }
}

TEST(VehicleDefinition, BadKeysAreNamed) {
  ExpectNamedError(Variant("  rear_left:\n", "  rear_middle:\n"), "wheel_imus.rear_middle");
  ExpectNamedError(Variant("wheel_imus:\n", "wheel_imu:\n  wheel_radius: 0.1\nwheel_imus:\n"),
                   "wheel_imu");
  ExpectNamedError(Variant("vehicle:", "vehicle:\n  wheel_side: left"), "vehicle.wheel_side");
  ExpectNamedError(Variant("vehicle:", "vehicle:\n  odometer_point: [0, 0, 0]"),
                   "vehicle.odometer_point");
  ExpectNamedError(Variant("  track_width: 0.5", "  track_width: -1"), "vehicle.track_width");
  ExpectNamedError(Variant("  track_width: 0.5       # m\n", ""), "vehicle.track_width");
  ExpectNamedError(Variant("  wheelbase: 0.8         # m\n", ""), "vehicle.wheelbase");
  ExpectNamedError(Variant("    wheel_radius: 0.11\n    slip_gain", "    wheel_radiu: 0.11\n    slip_gain"),
                   "wheel_imus.front_left.wheel_radiu");
  ExpectNamedError(Variant("    slip_gain: 0.005", "    slip_gain: 2"), "wheel_imus.front_left.slip_gain");
  ExpectNamedError(Variant("    wheel_radius: 0.11\n    slip_gain",
                           "    wheel_radius: 0.11\n    position: [1, 2]\n    slip_gain"),
                   "wheel_imus.front_left.position");
  ExpectNamedError(Variant("wheel_imus:\n", "wheel_imus: 3\nwheel_imuz:\n"), "wheel_imus");
  // track_width without wheel_imus would be unused.
  std::string smoke = ReadAll(kSmoke);
  smoke.replace(smoke.find("vehicle:"), 8, "vehicle:\n  track_width: 1.6");
  const std::string path = test::TestTempPath("single.yaml");
  std::ofstream(path) << smoke;
  ExpectNamedError(path, "vehicle.track_width");
}

// ---------------------------------------------------------------------------
// "horizontal error MAX" / "distance (reference)" of wheelins_run's summary.
double MaxErrorFraction(const std::string& config, const std::string& out) {
  const test::ProgramResult r = test::RunProgram(std::string(WHEELINS_RUN_BIN) + " --config " + config +
                                                 " --output " + out + " --progress=off --minloglevel=1");
  EXPECT_EQ(r.status, 0) << r.output;
  std::smatch max_error, distance;
  const bool ok = std::regex_search(r.output, max_error, std::regex(R"(horizontal error MAX\s+([0-9.]+) m)")) &&
                  std::regex_search(r.output, distance, std::regex(R"(distance \(reference\)\s+([0-9.]+) m)"));
  EXPECT_TRUE(ok) << r.output;
  return ok ? std::stod(max_error[1]) / std::stod(distance[1]) : 1.0;
}

TEST(VehicleSingleWheelRuns, EachWheelRunsThroughTheEkfLikeTheSingleWheel) {
  const std::filesystem::path dir = test::TestTempPath("ekf");
  std::filesystem::remove_all(dir);
  const SimulationConfig single = LoadSimulationConfig(kSmoke);
  WriteDataset(single, Simulate(single), (dir / "single").string());
  const SimulationConfig c = LoadSimulationConfig(kFourWheels);
  WriteDataset(c, Simulate(c), (dir / "vehicle").string());
  const double reference =
      MaxErrorFraction((dir / "single" / "wheel_imu.yaml").string(), (dir / "single_run").string());
  std::printf("single wheel (smoke): max horizontal error %.3f %% of the distance\n", 100.0 * reference);
  for (const WheelImuSpec& w : c.wheel_imus) {
    const double e = MaxErrorFraction((dir / "vehicle" / w.name / "wheel_imu.yaml").string(),
                                      (dir / ("run_" + w.name)).string());
    std::printf("%s: max horizontal error %.3f %% of the distance\n", w.name.c_str(), 100.0 * e);
    EXPECT_LT(e, kMaxEkfErrorFraction) << w.name;
    EXPECT_LT(e, kEkfErrorFactor * reference) << w.name;
    EXPECT_GT(e, reference / kEkfErrorFactor) << w.name;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace wheelins::simulator
