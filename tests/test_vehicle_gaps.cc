// Gaps and faults of a several-IMU run (issue 20 item 6; docs/vehicle.md
// "Gaps and faults"), through wheelins_run with both estimators (the fused
// batch, smoother/vehicle_batch.h, and the stacked EKF, ekf/vehicle_ekf.h),
// on the smoke route driven by a vehicle with a MEMS wheel IMU in each rear
// wheel (tests/data/vehicle_two_rear_wheels.yaml, simulated here):
//  - a gap of 1.5 s cut from rear_left's IMU file while driving is bridged
//    by rear_right without a jump: the largest step error of rear_left's
//    output (|(p_k+1 - p_k) - (P_k+1 - P_k)|, horizontal, P its truth) from
//    1 s before the gap to 3 s after it is below kMaxJump and below that of
//    rear_left alone (its single-IMU run, which dead-reckons across the
//    gap), and its horizontal error 1 s after the gap's end is within
//    kMaxExtraError of the run without the gap at the same epoch;
//  - rear_left's file ending at 60 % of the run: the run finishes, every
//    output of rear_right and the v origin reach the end, rear_left's stop
//    at its end, and the summary (printed and summary.txt) says so;
//  - rear_left's file starting 3 s late (in the static start): the run
//    finishes and the summary says so;
//  - estimation::VehicleOrigin goes on with the other wheels where the
//    first has ended or not started, estimation::SpanNotes names them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_program.h"
#include "support/test_temp_path.h"
#include "wheelins/core/io.h"
#include "wheelins/estimation/vehicle_geometry.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"

namespace wheelins {
namespace {

const std::string kTwoRearWheels =
    std::string(WHEELINS_TEST_DATA_DIR) + "/vehicle_two_rear_wheels.yaml";
constexpr double kGap = 1.5;           // [s] cut while driving
constexpr double kMinSpeed = 1.0;      // [m/s] driving: the gap and 4 s after it above this
constexpr double kJumpBefore = 1.0;    // [s] the jump window before the gap
constexpr double kJumpAfter = 3.0;     // [s] and after it
constexpr double kErrorAfter = 1.0;    // [s] after the gap's end: its error
// "Without a jump" (docs/vehicle.md "Gaps and faults"): the step error of
// the gapped chain's output at most the tie's position std (0.1 m), its
// error after the gap within it of the run without the gap.
constexpr double kMaxJump = 0.1;         // [m]
constexpr double kMaxExtraError = 0.1;   // [m]
constexpr double kEndFraction = 0.6;     // rear_left's file ends here
constexpr int kRecordDoubles = 7;        // wheelins_bin: t, gyro xyz, accel xyz (docs/formats.md)

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<double> ReadBin(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<double> v;
  double x;
  while (in.read(reinterpret_cast<char*>(&x), sizeof x)) v.push_back(x);
  return v;
}

// Rewrites path without the records whose time keep() rejects.
template <typename Keep>
void CutBin(const std::string& path, Keep keep) {
  const std::vector<double> v = ReadBin(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  for (std::size_t k = 0; k + kRecordDoubles <= v.size(); k += kRecordDoubles) {
    if (keep(v[k])) out.write(reinterpret_cast<const char*>(&v[k]), kRecordDoubles * sizeof(double));
  }
}

struct Data {
  std::filesystem::path dir;
  std::string clean;  // the simulated dataset
  TruthSeries truth;  // rear_left's
  static const Data& Get() {
    static const Data instance;
    return instance;
  }
  // A copy of the dataset for one case.
  std::string Copy(const std::string& name) const {
    const std::string to = (dir / name).string();
    std::filesystem::remove_all(to);
    std::filesystem::copy(clean, to, std::filesystem::copy_options::recursive);
    return to;
  }

 private:
  Data() : dir(test::TestTempPath("vehicle_gaps")) {
    std::filesystem::remove_all(dir);
    const simulator::SimulationConfig c = simulator::LoadSimulationConfig(kTwoRearWheels);
    clean = (dir / "data").string();
    simulator::WriteDataset(c, simulator::Simulate(c), clean);
    truth = ReadTruthFile(clean + "/rear_left/truth.txt");
  }
};

// The first time after the middle of the run from which the truth's speed
// stays above kMinSpeed for the gap and kJumpAfter + 1 s.
double GapStart(const TruthSeries& truth) {
  const double t_mid = 0.5 * (truth.front().t + truth.back().t);
  double start = -1.0;
  for (const TruthRecord& r : truth) {
    if (r.t < t_mid) continue;
    if (r.v_wheel_n.head<2>().norm() < kMinSpeed) {
      start = -1.0;
      continue;
    }
    if (start < 0.0) start = r.t;
    if (r.t - start >= kGap + kJumpAfter + 1.0) return start;
  }
  return -1.0;
}

test::ProgramResult RunApp(const std::string& config, const std::string& estimator,
                        const std::string& out) {
  return test::RunProgram(std::string(WHEELINS_RUN_BIN) + " --config " + config + " --estimator " +
                          estimator + " --output " + out + " --progress=off --minloglevel=2");
}

Vec3 TruthAt(const TruthSeries& truth, double t) {
  auto it = std::lower_bound(truth.begin(), truth.end(), t,
                             [](const TruthRecord& r, double x) { return r.t < x; });
  if (it == truth.begin()) return it->p_wheel_n;
  if (it == truth.end()) return truth.back().p_wheel_n;
  const TruthRecord& b = *it;
  const TruthRecord& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return (1.0 - w) * a.p_wheel_n + w * b.p_wheel_n;
}

double HorizontalError(const TrajectoryPoint& p, const TruthSeries& truth) {
  return (p.p_n - TruthAt(truth, p.t)).head<2>().norm();
}

const TrajectoryPoint& At(const Trajectory& x, double t) {
  auto it = std::lower_bound(x.begin(), x.end(), t,
                             [](const TrajectoryPoint& p, double s) { return p.t < s; });
  return it == x.end() ? x.back() : *it;
}

struct GapFigures {
  double jump = 0.0;         // [m]
  double extra_error = 0.0;  // [m] error after the gap minus that without the gap
};

GapFigures Figures(const Trajectory& gapped, const Trajectory& whole, const TruthSeries& truth,
                   double t_gap) {
  GapFigures f;
  for (std::size_t k = 0; k + 1 < gapped.size(); ++k) {
    if (gapped[k].t < t_gap - kJumpBefore || gapped[k + 1].t > t_gap + kGap + kJumpAfter) continue;
    const Vec3 d_est = gapped[k + 1].p_n - gapped[k].p_n;
    const Vec3 d_true = TruthAt(truth, gapped[k + 1].t) - TruthAt(truth, gapped[k].t);
    f.jump = std::max(f.jump, (d_est - d_true).head<2>().norm());
  }
  const TrajectoryPoint& p = At(gapped, t_gap + kGap + kErrorAfter);
  f.extra_error = HorizontalError(p, truth) - HorizontalError(At(whole, p.t), truth);
  return f;
}

Trajectory Wheel(const std::string& out) {
  return ReadTrajectory(out + "/rear_left/vehicle.txt", TrajectoryFormat::kWheelInsTraj);
}

class VehicleGaps : public ::testing::TestWithParam<std::string> {};

TEST_P(VehicleGaps, AGapInOneHubIsBridgedByTheOtherWithoutAJump) {
  const std::string estimator = GetParam();
  const Data& d = Data::Get();
  const double t_gap = GapStart(d.truth);
  ASSERT_GT(t_gap, 0.0) << "no drive of " << kGap + kJumpAfter + 1.0 << " s in the second half";
  const std::string data = d.Copy("gap_" + estimator);
  CutBin(data + "/rear_left/wheel_imu.bin", [&](double t) { return t <= t_gap || t > t_gap + kGap; });
  const std::string out = (d.dir / ("out_gap_" + estimator)).string();
  const std::string whole = (d.dir / ("out_whole_" + estimator)).string();
  const std::string single = (d.dir / ("out_single_gap_" + estimator)).string();
  const std::string single_whole = (d.dir / ("out_single_whole_" + estimator)).string();
  for (const auto& [config, o] :
       {std::pair{data + "/vehicle.yaml", out}, std::pair{d.clean + "/vehicle.yaml", whole},
        std::pair{data + "/rear_left/wheel_imu.yaml", single + "/rear_left"},
        std::pair{d.clean + "/rear_left/wheel_imu.yaml", single_whole + "/rear_left"}}) {
    const test::ProgramResult r = RunApp(config, estimator, o);
    ASSERT_EQ(r.status, 0) << config << "\n" << r.output;
  }
  const GapFigures fused = Figures(Wheel(out), Wheel(whole), d.truth, t_gap);
  const GapFigures alone = Figures(Wheel(single), Wheel(single_whole), d.truth, t_gap);
  std::printf("%s, gap of %.1f s at t = %.2f s: fused jump %.3f m, extra error %.3f m; alone %.3f m, "
              "%.3f m\n",
              estimator.c_str(), kGap, t_gap, fused.jump, fused.extra_error, alone.jump,
              alone.extra_error);
  EXPECT_LT(fused.jump, kMaxJump);
  EXPECT_LT(std::abs(fused.extra_error), kMaxExtraError);
  // The other wheel bridges what the chain alone dead-reckons across the gap.
  EXPECT_LT(fused.jump, alone.jump);
  // The other chain keeps its own outputs across the gap.
  const Trajectory right =
      ReadTrajectory(out + "/rear_right/vehicle.txt", TrajectoryFormat::kWheelInsTraj);
  EXPECT_NEAR(right.back().t, d.truth.back().t, 0.1);
}

TEST_P(VehicleGaps, AHubWhoseFileEndsEarlyLeavesTheRunGoingOnTheOther) {
  const std::string estimator = GetParam();
  const Data& d = Data::Get();
  const double t_end = d.truth.front().t + kEndFraction * (d.truth.back().t - d.truth.front().t);
  const std::string data = d.Copy("end_" + estimator);
  CutBin(data + "/rear_left/wheel_imu.bin", [&](double t) { return t <= t_end; });
  const std::string out = (d.dir / ("out_end_" + estimator)).string();
  const test::ProgramResult r = RunApp(data + "/vehicle.yaml", estimator, out);
  ASSERT_EQ(r.status, 0) << r.output;
  const double t_last = d.truth.back().t;
  const Trajectory left = Wheel(out);
  const Trajectory right =
      ReadTrajectory(out + "/rear_right/vehicle.txt", TrajectoryFormat::kWheelInsTraj);
  const Trajectory origin = ReadTrajectory(out + "/vehicle.txt", TrajectoryFormat::kWheelInsTraj);
  ASSERT_FALSE(left.empty());
  constexpr double kEndTolerance = 0.1;  // [s]
  EXPECT_NEAR(left.back().t, t_end, kEndTolerance);
  EXPECT_NEAR(right.back().t, t_last, kEndTolerance);
  EXPECT_NEAR(origin.back().t, t_last, kEndTolerance);
  // The surviving chain stays on its truth to the end (1.5 % of the 68 m
  // route: the chain alone after the end of the other, a wide bound).
  const TruthSeries right_truth = ReadTruthFile(d.clean + "/rear_right/truth.txt");
  constexpr double kMaxFinalError = 1.0;  // [m]
  EXPECT_LT(HorizontalError(right.back(), right_truth), kMaxFinalError);
  const std::string said = "rear_left: IMU ends at t = ";
  EXPECT_NE(r.output.find(said), std::string::npos) << r.output;
  const std::string summary = ReadAll(out + "/summary.txt");
  EXPECT_NE(summary.find(said), std::string::npos) << summary;
  EXPECT_NE(summary.find("the run goes on with rear_right"), std::string::npos) << summary;
}

// A hub whose file starts late, within the static start (10 s): the run
// starts with the other, the late chain initialises on its own static
// period and goes to the end, the summary says so.
TEST_P(VehicleGaps, AHubThatStartsLateIsSaid) {
  constexpr double kLateStart = 3.0;  // [s] after the first sample (the static start is 10 s)
  const std::string estimator = GetParam();
  const Data& d = Data::Get();
  const double t_start = d.truth.front().t + kLateStart;
  const std::string data = d.Copy("late_" + estimator);
  CutBin(data + "/rear_left/wheel_imu.bin", [&](double t) { return t >= t_start; });
  const std::string out = (d.dir / ("out_late_" + estimator)).string();
  const test::ProgramResult r = RunApp(data + "/vehicle.yaml", estimator, out);
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string summary = ReadAll(out + "/summary.txt");
  EXPECT_NE(summary.find("rear_left: IMU starts at t = "), std::string::npos) << summary;
  EXPECT_NE(summary.find("the run starts with rear_right"), std::string::npos) << summary;
  const Trajectory left = Wheel(out);
  ASSERT_FALSE(left.empty());
  EXPECT_GE(left.front().t, t_start - 1e-6);
  constexpr double kEndTolerance = 0.1;  // [s]
  EXPECT_NEAR(left.back().t, d.truth.back().t, kEndTolerance);
}

// Wheel centres on a straight line north at 1 m/s, one epoch per second.
Trajectory Straight(double t0, double t1, double east) {
  Trajectory x;
  for (double t = t0; t <= t1 + 1e-9; t += 1.0) {
    TrajectoryPoint p;
    p.t = t;
    p.p_n = Vec3(t, east, 0.0);
    p.v_n = Vec3(1.0, 0.0, 0.0);
    x.push_back(p);
  }
  return x;
}

TEST(VehicleOrigin, GoesOnWithTheOtherWheelWhereTheFirstHasNoEpochs) {
  constexpr double kTrack = 2.0;        // [m]
  constexpr double kMaxSpacing = 1.5;   // [s] (epochs 1 s apart: 2 s is a gap)
  // The left wheel from 2 to 8 s with a gap from 4 to 6 s; the right one throughout.
  Trajectory left = Straight(2.0, 4.0, -0.5 * kTrack);
  const Trajectory after = Straight(6.0, 8.0, -0.5 * kTrack);
  left.insert(left.end(), after.begin(), after.end());
  const Trajectory right = Straight(0.0, 10.0, 0.5 * kTrack);
  const std::vector<Vec3> p_v = {Vec3(0.0, -0.5 * kTrack, 0.0), Vec3(0.0, 0.5 * kTrack, 0.0)};
  const Trajectory origin = estimation::VehicleOrigin({&left, &right}, p_v, kMaxSpacing);
  ASSERT_EQ(origin.size(), right.size());  // every second from 0 to 10, once (5 s from the right)
  for (std::size_t k = 0; k < origin.size(); ++k) {
    EXPECT_DOUBLE_EQ(origin[k].t, right[k].t);
    // The attitude is the identity: the v origin is between the two centres.
    EXPECT_NEAR((origin[k].p_n - Vec3(right[k].t, 0.0, 0.0)).norm(), 0.0, 1e-12) << origin[k].t;
  }
}

TEST(SpanNotes, NamesTheChainThatEndsEarlyOrStartsLate) {
  EXPECT_EQ(estimation::SpanNotes({{"rear_left", 0.0, 100.0}, {"rear_right", 0.0, 100.2}}), "");
  const std::string ends =
      estimation::SpanNotes({{"rear_left", 0.0, 60.0}, {"rear_right", 0.0, 100.0}});
  EXPECT_NE(ends.find("rear_left: IMU ends at t = 60.000 s (40.0 s before the others); the run "
                      "goes on with rear_right"),
            std::string::npos)
      << ends;
  EXPECT_EQ(ends.find("rear_right:"), std::string::npos) << ends;
  const std::string starts =
      estimation::SpanNotes({{"rear_left", 0.0, 100.0}, {"rear_right", 5.0, 100.0}});
  EXPECT_NE(starts.find("rear_right: IMU starts at t = 5.000 s (5.0 s after the others); the run "
                        "starts with rear_left"),
            std::string::npos)
      << starts;
}

INSTANTIATE_TEST_SUITE_P(Estimators, VehicleGaps, ::testing::Values("batch", "ekf"));

}  // namespace
}  // namespace wheelins
