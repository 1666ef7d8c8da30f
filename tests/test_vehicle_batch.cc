// The several-IMU batch end to end (smoother/vehicle_batch.h, wheelins_run
// with a vehicle config; docs/vehicle.md): a vehicle with a wheel IMU in
// each wheel on the smoke route (tests/data/vehicle_four_wheels.yaml,
// simulated here with MEMS errors, three seeds), its two rear wheels fused
// in one graph against each rear wheel's own single-IMU batch. The fused
// chains must beat the mean of the single-wheel runs in horizontal error
// and vehicle heading (the rigid axle makes the two headings one and adds the
// differential odometry of the two wheels), the v origin's trajectory must
// be scored, and the chains' nodes must be tied one to one.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "support/run_program.h"
#include "support/test_temp_path.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"

namespace wheelins {
namespace {

const std::string kFourWheels = std::string(WHEELINS_TEST_DATA_DIR) + "/vehicle_four_wheels.yaml";
// The fused mean over the seeds against the single-wheel mean: heading
// the issue's 0.8 x (two equal wheels averaged give 0.71 x); on this 69 m
// route the horizontal error is mostly not the heading's (measured 0.79 x),
// so only "not worse" is asked of it here (docs/vehicle.md has the long
// routes).
constexpr double kMaxHeadingRatio = 0.8;
constexpr double kMaxHorizontalRatio = 1.0;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double Figure(const std::string& text, const std::string& label, const std::string& where) {
  std::smatch m;
  const bool ok = std::regex_search(text, m, std::regex(label + R"(\s+([0-9.]+) )"));
  EXPECT_TRUE(ok) << label << " not in " << where << ":\n" << text;
  return ok ? std::stod(m[1]) : 1e9;
}

struct Errors {
  double drift = 0.0;    // horizontal error RMS [m] (the route is 69 m: no 100 m drift rate)
  double heading = 0.0;  // vehicle heading error RMS [deg]
};

Errors Read(const std::string& summary_file) {
  const std::string text = ReadAll(summary_file);
  return {Figure(text, "horizontal error RMS", summary_file),
          Figure(text, "vehicle heading error RMS", summary_file)};
}

void RunBatch(const std::string& config, const std::string& out) {
  const test::ProgramResult r =
      test::RunProgram(std::string(WHEELINS_RUN_BIN) + " --config " + config +
                       " --estimator batch --output " + out + " --progress=off --minloglevel=1");
  ASSERT_EQ(r.status, 0) << r.output;
}

TEST(VehicleBatch, TwoRearWheelsFusedBeatTheSingleWheelRuns) {
  const std::filesystem::path dir = test::TestTempPath("vehicle");
  std::filesystem::remove_all(dir);
  Errors single, fused;
  int n = 0;
  for (const int seed : {7, 8, 9}) {
    simulator::SimulationConfig c = simulator::LoadSimulationConfig(kFourWheels);
    c.seed = seed;
    const std::string data = (dir / ("data" + std::to_string(seed))).string();
    simulator::WriteDataset(c, simulator::Simulate(c), data);
    const std::string out = (dir / ("fused" + std::to_string(seed))).string();
    RunBatch(data + "/vehicle.yaml", out);
    const std::string summary = ReadAll(out + "/summary.txt");
    // Two chains, every node of the left one tied to the right one.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        summary, m, std::regex(R"(rigid axle rear_left - rear_right: ([0-9]+) ties \(([0-9]+) nodes)")))
        << summary;
    EXPECT_GT(std::stoi(m[1]), 100);
    EXPECT_EQ(std::stoi(m[2]), 0);
    EXPECT_NE(summary.find("front_left: a steered front wheel, not fused yet"), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(out + "/vehicle.txt"));
    EXPECT_TRUE(std::filesystem::exists(out + "/scores.json"));
    for (const std::string wheel : {"rear_left", "rear_right"}) {
      const std::string single_out = (dir / ("single" + std::to_string(seed) + wheel)).string();
      RunBatch(data + "/" + wheel + "/wheel_imu.yaml", single_out);
      const Errors s = Read(single_out + "/summary.txt");
      const Errors f = Read(out + "/" + wheel + "/summary.txt");
      std::printf("seed %d %s: horizontal RMS %.3f m -> %.3f m, heading RMS %.3f -> %.3f deg\n", seed,
                  wheel.c_str(), s.drift, f.drift, s.heading, f.heading);
      single.drift += s.drift;
      single.heading += s.heading;
      fused.drift += f.drift;
      fused.heading += f.heading;
      ++n;
    }
  }
  std::printf("mean of %d: single horizontal %.3f m, heading %.3f deg; fused %.3f m, %.3f deg\n", n,
              single.drift / n, single.heading / n, fused.drift / n, fused.heading / n);
  EXPECT_LT(fused.drift, kMaxHorizontalRatio * single.drift);
  EXPECT_LT(fused.heading, kMaxHeadingRatio * single.heading);
  std::filesystem::remove_all(dir);
}

// --estimator ekf on the same config runs the stacked EKF (ekf/vehicle_ekf.h)
// with the same outputs; --estimator smoother the vehicle sliding window
// (smoother/vehicle_window.h) with the single window's smoothed files too.
TEST(VehicleBatch, TheAppRunsTheStackedEkfAndTheWindow) {
  const std::filesystem::path dir = test::TestTempPath("vehicle_ekf");
  std::filesystem::remove_all(dir);
  const simulator::SimulationConfig c = simulator::LoadSimulationConfig(kFourWheels);
  const std::string data = (dir / "data").string();
  simulator::WriteDataset(c, simulator::Simulate(c), data);
  const std::string out = (dir / "ekf").string();
  const test::ProgramResult r =
      test::RunProgram(std::string(WHEELINS_RUN_BIN) + " --config " + data +
                       "/vehicle.yaml --estimator ekf --output " + out + " --progress=off --minloglevel=1");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const std::string f : {"/vehicle.txt", "/scores.json", "/summary.txt", "/rear_left/vehicle.txt",
                              "/rear_left/scores.json", "/rear_right/scores.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out + f)) << f;
  }
  EXPECT_NE(r.output.find("Score of ekf wheel_imu rear_left"), std::string::npos) << r.output;
  const std::string window = (dir / "w").string();
  const test::ProgramResult w =
      test::RunProgram(std::string(WHEELINS_RUN_BIN) + " --config " + data +
                       "/vehicle.yaml --estimator smoother --output " + window +
                       " --progress=off --minloglevel=1");
  ASSERT_EQ(w.status, 0) << w.output;
  for (const std::string f : {"/vehicle.txt", "/scores.json", "/summary.txt", "/timing.txt",
                              "/rear_left/traj.txt", "/rear_left/traj_smoothed.txt",
                              "/rear_left/vehicle_smoothed.txt", "/rear_left/scores_smoothed.json",
                              "/rear_right/scores.json", "/rear_right/summary.txt"}) {
    EXPECT_TRUE(std::filesystem::exists(window + f)) << f;
  }
  EXPECT_NE(w.output.find("Score of smoother wheel_imu rear_left causal"), std::string::npos)
      << w.output;
  EXPECT_NE(w.output.find("rigid axle rear_left - rear_right"), std::string::npos) << w.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace wheelins
