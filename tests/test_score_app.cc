// wheelins_score end to end: files written with the core writers (io.h), the
// program run as a user would, its JSON read back. The cases are the
// hand-computed ones of test_evaluation.cc (a 1 % scale error is a 1 %
// drift rate) in the file layouts the program auto-detects.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "wheelins/core/geodesy.h"
#include "wheelins/core/io.h"
#include "support/run_program.h"
#include "support/test_temp_path.h"

#ifndef WHEELINS_SCORE_BIN
#error "WHEELINS_SCORE_BIN (path of wheelins_score) must be defined"
#endif

namespace wheelins {
namespace {

constexpr double kSpeed = 2.0;                   // [m/s]
constexpr double kDt = 0.5;                      // [s]
constexpr int kRecords = 401;                    // 400 m
constexpr double kRouteHeading = 30.0 * kDegToRad;
constexpr double kWheelRadius = 0.3;             // [m]
constexpr double kScaleError = 0.01;
constexpr double kPercent = 100.0;

// Files of the running test alone (tests run in parallel processes).
std::string TempPath(const std::string& name) { return test::TestTempPath(name); }

TruthSeries StraightTruth() {
  TruthSeries truth(kRecords);
  const Vec3 dir(std::cos(kRouteHeading), std::sin(kRouteHeading), 0.0);
  for (int i = 0; i < kRecords; ++i) {
    TruthRecord& r = truth[i];
    r.t = i * kDt;
    r.distance = kSpeed * r.t;
    r.p_wheel_n = r.distance * dir;
    r.p_imu_n = r.p_wheel_n;
    r.v_wheel_n = kSpeed * dir;
    r.rpy_vehicle = Vec3(0.0, 0.0, kRouteHeading);
    // A Wheel-IMU on a right axle: C_n_b = Rz(psi + 90 deg) Rx(alpha),
    // alpha = -d / r (conventions.h).
    r.rpy_imu = MatrixToEuler<double>(Mat3(Rz(kRouteHeading + AxleYaw(AxleDirection::kRight)) *
                                           Rx(-r.distance / kWheelRadius)));
  }
  return truth;
}

// The Wheel-IMU's trajectory with a 1 % scale error on the distance.
Trajectory ScaledImuEstimate(const TruthSeries& truth) {
  Trajectory est;
  for (const TruthRecord& r : truth) {
    TrajectoryPoint p;
    p.t = r.t;
    p.p_n = (1.0 + kScaleError) * r.p_imu_n;
    p.v_n = (1.0 + kScaleError) * r.v_wheel_n;
    p.q_n_x = QuatFromEuler(r.rpy_imu);
    est.push_back(p);
  }
  return est;
}

using RunResult = test::ProgramResult;

RunResult RunScore(const std::string& args) {
  return test::RunProgram(std::string(WHEELINS_SCORE_BIN) + " " + args);
}

double JsonNumber(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string json = ss.str();
  const std::string pattern = "\"" + key + "\": ";
  const std::size_t at = json.find(pattern);
  if (at == std::string::npos) {
    ADD_FAILURE() << key << " not in " << json;
    return std::nan("");
  }
  return std::stod(json.substr(at + pattern.size()));
}

TEST(ScoreApp, WheelInsTrajAgainstProjectTruth) {
  const TruthSeries truth = StraightTruth();
  const std::string truth_path = TempPath("truth.txt");
  const std::string est_path = TempPath("traj.txt");
  const std::string json = TempPath("scores.json");
  WriteTruth(truth_path, truth);
  WriteTrajectory(est_path, ScaledImuEstimate(truth), TrajectoryFormat::kWheelInsTraj);
  const RunResult r = RunScore("--estimate " + est_path + " --truth " + truth_path +
                               " --estimate_frame imu --axle right --json " + json);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("drift rate MEAN"), std::string::npos) << r.output;
  // Written to 6 decimals (um): the figures hold to well below 1e-4 %.
  EXPECT_NEAR(JsonNumber(json, "drift_mean_pct"), kScaleError * kPercent, 1e-4);
  EXPECT_NEAR(JsonNumber(json, "drift_std_pct"), 0.0, 1e-4);
  EXPECT_NEAR(JsonNumber(json, "drift_K"), 4.0, 0.0);
  // The vehicle heading is recovered from the spinning IMU's attitude.
  EXPECT_NEAR(JsonNumber(json, "heading_max_deg"), 0.0, 1e-5);
  EXPECT_NEAR(JsonNumber(json, "align_yaw_deg"), 0.0, 1e-5);
}

TEST(ScoreApp, TumAgainstI2NavReference) {
  const TruthSeries truth = StraightTruth();
  // The reference as an i2Nav .nav file about an origin at 30 deg N.
  const Geodetic origin{30.5 * kDegToRad, 114.3 * kDegToRad, 20.0};
  const LocalNed ned(origin);
  const double week = 2200.0, sow0 = 3600.0;
  const std::string nav_path = TempPath("ref.nav");
  {
    std::ofstream nav(nav_path);
    nav.precision(12);
    for (const TruthRecord& r : truth) {
      const Geodetic g = ned.FromNed(r.p_wheel_n);
      nav << week << " " << sow0 + r.t << " " << g.lat * kRadToDeg << " " << g.lon * kRadToDeg
          << " " << g.h << " " << r.v_wheel_n.x() << " " << r.v_wheel_n.y() << " "
          << r.v_wheel_n.z() << " 0 0 " << r.rpy_vehicle.z() * kRadToDeg << "\n";
    }
  }
  Trajectory est = ScaledImuEstimate(truth);
  for (TrajectoryPoint& p : est) p.t += sow0;
  const std::string est_path = TempPath("traj.tum");
  const std::string json = TempPath("scores_tum.json");
  WriteTrajectory(est_path, est, TrajectoryFormat::kTum);
  const RunResult r = RunScore("--estimate " + est_path + " --truth " + nav_path +
                               " --estimate_frame imu --json " + json);
  ASSERT_EQ(r.status, 0) << r.output;
  // The .nav distance is the path length of the converted positions.
  EXPECT_NEAR(JsonNumber(json, "distance_m"), truth.back().distance, 1e-3);
  // Distances accumulated from rounded lat/lon can put the epoch at k l just
  // past k l; the maximum then comes from the epoch one step (1 m) earlier:
  // r_k lies within kScaleError * [1 - step / (k l), 1].
  const double step = kSpeed * kDt, increment = 100.0;
  EXPECT_NEAR(JsonNumber(json, "drift_mean_pct"), kScaleError * kPercent,
              kScaleError * kPercent * step / increment);
}

TEST(ScoreApp, BadInputNamesFileAndLine) {
  const std::string bad = TempPath("bad.txt");
  {
    std::ofstream out(bad);
    out << "# a header\n0 1 2 3 4 5 6 7 8\n";  // 9 columns: neither layout
  }
  const std::string truth_path = TempPath("truth_bad.txt");
  WriteTruth(truth_path, StraightTruth());
  const RunResult r = RunScore("--estimate " + bad + " --truth " + truth_path);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(bad + ": line 2"), std::string::npos) << r.output;
  const RunResult flags = RunScore("--estimate " + bad + " --truth " + truth_path +
                                   " --align umeyama");
  EXPECT_EQ(flags.status, 1);
  EXPECT_NE(flags.output.find("--align"), std::string::npos) << flags.output;
}

}  // namespace
}  // namespace wheelins
