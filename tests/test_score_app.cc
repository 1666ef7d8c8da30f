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
#include "wheelins/core/outage_schedule.h"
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

// --outages: the 1 % scale error gives e(t) = kScaleError |p(t)| =
// kScaleError kSpeed t; the outage figures follow from it (outages.h), and
// they are not aligned even with --align se3 (which moves the estimate).
TEST(ScoreApp, OutagesScoredUnalignedIntoJsonAndCsv) {
  const TruthSeries truth = StraightTruth();
  const std::string truth_path = TempPath("truth_outages.txt");
  const std::string est_path = TempPath("traj_outages.txt");
  const std::string outages_path = TempPath("gnss_outages.txt");
  const std::string json = TempPath("scores_outages.json");
  const std::string csv = TempPath("scores_outages.csv");
  const TimeInterval outage{50.0, 80.0};
  WriteTruth(truth_path, truth);
  WriteTrajectory(est_path, ScaledImuEstimate(truth), TrajectoryFormat::kWheelInsTraj);
  WriteOutageFile(outages_path, {outage});
  std::remove(csv.c_str());
  const RunResult r = RunScore("--estimate " + est_path + " --truth " + truth_path +
                               " --estimate_frame imu --align se3 --outages " + outages_path +
                               " --json " + json + " --csv " + csv);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("GNSS outages"), std::string::npos) << r.output;
  const auto error_at = [](double t) { return kScaleError * kSpeed * t; };
  double last_inside = 0.0, sum2_outside = 0.0;
  int outside = 0;
  for (const TruthRecord& rec : truth) {
    if (rec.t >= outage.start && rec.t < outage.end) {
      last_inside = rec.t;
    } else {
      sum2_outside += error_at(rec.t) * error_at(rec.t);
      ++outside;
    }
  }
  const double largest = error_at(last_inside), distance = kSpeed * (outage.end - outage.start);
  // Written with 9 significant digits.
  EXPECT_NEAR(JsonNumber(json, "largest_horizontal_rms_m"), largest, 1e-6);
  EXPECT_NEAR(JsonNumber(json, "end_horizontal_m"), largest, 1e-6);
  EXPECT_NEAR(JsonNumber(json, "end_t_s"), last_inside, 1e-9);
  EXPECT_NEAR(JsonNumber(json, "largest_over_distance_pct"), largest / distance * kPercent, 1e-6);
  EXPECT_NEAR(JsonNumber(json, "outside_horizontal_rms_m"), std::sqrt(sum2_outside / outside),
              1e-6);
  EXPECT_NEAR(JsonNumber(json, "outside_heading_rms_deg"), 0.0, 1e-5);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_NE(header.find("outage_largest_horizontal_rms_m"), std::string::npos) << header;
  // A row without outages does not go under that header.
  const RunResult mixed = RunScore("--estimate " + est_path + " --truth " + truth_path +
                                   " --estimate_frame imu --csv " + csv);
  EXPECT_EQ(mixed.status, 1) << mixed.output;
  EXPECT_NE(mixed.output.find(csv + ": line 1"), std::string::npos) << mixed.output;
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
