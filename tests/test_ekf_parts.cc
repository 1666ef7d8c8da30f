// Tests of the EKF's parts: time-window averaging and update scheduling
// (independent of the IMU rate), the stationary detector, the initial
// alignment (tilt, heading for both axle directions and mounting angles,
// clear errors), the `ekf:` options (errors name the key), gap handling and
// the output files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>
#include <filesystem>
#include <fstream>

#include "smoke_motion.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/estimation/initialization.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/ekf/wheel_ins_filter.h"
#include "wheelins/frontend/window_average.h"
#include "wheelins/factors/model_util.h"

namespace wheelins {
namespace ekf {
namespace {

// x(t) = a + b t sampled as interval averages at `rate`; the window mean of
// the last W seconds is a + b (t - W / 2) whatever the rate.
TEST(WindowAverage, MeanOverTheWindowIndependentOfRate) {
  constexpr double kWindow = 0.1;
  constexpr double kA = 2.0, kB = 3.0;
  for (double rate : {100.0, 200.0, 400.0, 125.0}) {
    frontend::WindowAverage avg(kWindow);
    const double dt = 1.0 / rate;
    double t = 0.0;
    for (int k = 1; k <= static_cast<int>(rate); ++k) {
      t = k * dt;
      const double mean_over_interval = kA + kB * (t - 0.5 * dt);
      avg.Add(t, dt, Vec3::Constant(mean_over_interval));
    }
    ASSERT_TRUE(avg.Full());
    EXPECT_NEAR(avg.Span(), kWindow, 0.5 * dt + 1e-12) << "rate " << rate;
    EXPECT_NEAR(avg.Mean().x(), kA + kB * (t - 0.5 * avg.Span()), 1e-9) << "rate " << rate;
  }
  frontend::WindowAverage avg(kWindow);
  avg.Add(0.01, 0.01, Vec3::Ones());
  EXPECT_FALSE(avg.Full());
  avg.Clear();
  EXPECT_EQ(avg.size(), 0u);
}

TEST(UpdateScheduler, FiresEveryIntervalOnTheDataClock) {
  for (double rate : {200.0, 120.0}) {
    frontend::UpdateScheduler s(0.5);
    s.Start(0.0);
    int fired = 0;
    for (int k = 1; k <= static_cast<int>(10 * rate); ++k) {
      const double t = k / rate;
      if (s.Due(t)) {
        ++fired;
        s.Mark(t);
      }
    }
    EXPECT_EQ(fired, 20) << "rate " << rate;
  }
}

// With an anchor: updates at the first sample at or after each tick
// anchor + k interval, whatever the sample clock's phase; two clocks 3 ms
// apart update at most one sample apart.
TEST(UpdateScheduler, AnchoredTicksAlignTwoClocks) {
  const double rate = 120.0, anchor = 0.0, interval = 0.5;
  std::vector<double> epochs[2];
  const double phase[2] = {0.0012, 0.0042};
  for (int c = 0; c < 2; ++c) {
    frontend::UpdateScheduler s(interval, anchor);
    s.Start(phase[c] + 0.37);  // the start is off the ticks
    for (int k = 50; k <= static_cast<int>(10 * rate); ++k) {
      const double t = phase[c] + k / rate;
      if (s.Due(t)) {
        epochs[c].push_back(t);
        s.Mark(t);
      }
    }
  }
  ASSERT_EQ(epochs[0].size(), epochs[1].size());
  ASSERT_GE(epochs[0].size(), 18u);
  for (std::size_t i = 0; i < epochs[0].size(); ++i) {
    EXPECT_LE(std::abs(epochs[0][i] - epochs[1][i]), 1.0 / rate + 1e-9) << i;
    const double tick = std::floor(epochs[0][i] / interval) * interval;
    EXPECT_LT(epochs[0][i] - tick, 1.0 / rate) << "not the first sample after its tick";
  }
}

TEST(StationaryDetector, FiresAtRestNotWhenRolling) {
  estimation::StationaryOptions o;
  o.vrw = 3.0 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  estimation::StationaryDetector det(o);
  const double dt = 0.005;
  ImuSample s;
  s.dt = dt;
  s.accel = Vec3(0.0, 0.0, -kDefaultGravity);
  for (int k = 1; k <= 200; ++k) {
    s.t = k * dt;
    det.Add(s);
  }
  EXPECT_TRUE(det.Stationary(0.0));
  EXPECT_FALSE(det.Stationary(1.0)) << "a wheel speed above speed_max";
  // Rolling: the axle rate and gravity turning in the wheel plane.
  for (int k = 201; k <= 400; ++k) {
    s.t = k * dt;
    const double alpha = -10.0 * s.t;
    s.gyro = Vec3(-10.0, 0.0, 0.0);
    s.accel = -(Rx(alpha).transpose() * Vec3(0.0, 0.0, kDefaultGravity));
    det.Add(s);
  }
  EXPECT_FALSE(det.Stationary(0.0));
  det.Clear();
  EXPECT_FALSE(det.Stationary(0.0)) << "an empty window is not stationary";
}

RunConfig StaticConfig(const WheelInstallation& inst) {
  RunConfig c;
  c.config_path = "run.yaml";
  c.installation = inst;
  c.initial.static_duration = 2.0;
  return c;
}

ImuSeries StaticSamples(const Mat3& C_n_b, const Vec3& gyro_bias, double seconds) {
  ImuSeries out;
  const double dt = 0.005;
  for (int k = 0; k <= static_cast<int>(seconds / dt); ++k) {
    ImuSample s;
    s.t = 100.0 + k * dt;
    s.dt = k == 0 ? 0.0 : dt;
    s.gyro = gyro_bias;
    s.accel = -C_n_b.transpose() * Vec3(0.0, 0.0, kDefaultGravity);
    out.push_back(s);
  }
  return out;
}

TEST(Alignment, TiltGyroBiasAndVehicleHeadingForBothAxlesAndMountingAngles) {
  const double psi_v = 40.0 * kDegToRad;
  for (AxleDirection axle : {AxleDirection::kRight, AxleDirection::kLeft}) {
    WheelInstallation inst;
    inst.wheel_radius = 0.3;
    inst.axle = axle;
    inst.mount_heading = -4.5 * kDegToRad;
    inst.mount_pitch = 2.5 * kDegToRad;
    // True attitude: C_n_b = Rz(psi_v) C_v_w Rx(alpha) C_w_b (conventions.h).
    const double alpha = 0.7;
    const Mat3 C_n_b = Rz(psi_v) * Rz(AxleYaw(axle)) * Rx(alpha) * inst.C_w_b();
    const Vec3 bias(1e-3, -2e-3, 5e-4);
    RunConfig c = StaticConfig(inst);
    c.initial.vehicle_heading = psi_v;
    const estimation::AlignmentResult a = estimation::InitialAlignment(c, estimation::Mode::kWheelImu, StaticSamples(C_n_b, bias, 3.0));
    EXPECT_TRUE(a.from_static);
    EXPECT_LT(LogSO3(a.nav.C_n_b() * C_n_b.transpose()).norm(), 1e-9);
    EXPECT_LT((a.errors.bg - bias).norm(), 1e-12);
    Mat3 C_n_v;
    ASSERT_TRUE(factors::LevelVehicleFromAxle<double>(a.nav.C_n_b(), inst.C_w_b(), axle, &C_n_v));
    EXPECT_NEAR(WrapPi(Heading<double>(C_n_v) - psi_v), 0.0, 1e-9);
  }
}

TEST(Alignment, ClearErrorsWhenImpossible) {
  WheelInstallation inst;
  inst.wheel_radius = 0.3;
  const ImuSeries samples = StaticSamples(Mat3::Identity(), Vec3::Zero(), 3.0);
  RunConfig no_heading = StaticConfig(inst);
  try {
    estimation::InitialAlignment(no_heading, estimation::Mode::kWheelImu, samples);
    FAIL() << "no heading must be an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "run.yaml");
    EXPECT_NE(std::string(e.what()).find("initial.vehicle_heading"), std::string::npos);
  }
  RunConfig nothing = StaticConfig(inst);
  nothing.initial.static_duration = 0.0;
  try {
    estimation::InitialAlignment(nothing, estimation::Mode::kWheelImu, samples);
    FAIL() << "no attitude and no static period must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("initial.static_duration"), std::string::npos);
  }
  // The original layout: IMU yaw 0 as the original program, tilt from the data.
  RunConfig original = StaticConfig(inst);
  original.original_layout = true;
  const estimation::AlignmentResult a = estimation::InitialAlignment(original, estimation::Mode::kWheelImu, samples);
  EXPECT_NEAR(EulerFromQuat(a.nav.q_n_b).z(), 0.0, 1e-12);
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(EkfOptions, ReadsTheSectionAndNamesBadKeys) {
  const std::string path = WriteFile("wheelins_ekf_options.yaml",
                                     "ekf:\n  state_dim: 15\n  mode: odo_ins\n"
                                     "  raw_gyro_offset: [150, 0, 0]\n"
                                     "  road_slope_std: 3\n"
                                     "  stationary:\n    zihr_rate_std: 0.5\n");
  const ConfigReader root = ConfigReader::Load(path);
  const EkfOptions o = ReadEkfOptions(root.Child("ekf"));
  EXPECT_EQ(o.state_dim, 15);
  EXPECT_EQ(o.mode, estimation::Mode::kOdoIns);
  EXPECT_FALSE(o.mode_auto);
  EXPECT_NEAR(o.raw_gyro_offset.x(), 150.0 * kDegPerHourToRadPerSec, 1e-15);
  EXPECT_NEAR(o.zihr_rate_std, 0.5 * kDegPerHourToRadPerSec, 1e-18);
  EXPECT_NEAR(o.road_slope_std, 3.0 * kDegToRad, 1e-15);
  EXPECT_NO_THROW(root.CheckNoUnknownKeys());

  const std::string bad = WriteFile("wheelins_ekf_bad.yaml", "ekf:\n  state_dim: 12\n");
  try {
    ReadEkfOptions(ConfigReader::Load(bad).Child("ekf"));
    FAIL() << "state_dim 12 must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ekf.state_dim"), std::string::npos) << e.what();
  }
  const std::string typo = WriteFile("wheelins_ekf_typo.yaml", "ekf:\n  gate_probabilty: 0.99\n");
  const ConfigReader r = ConfigReader::Load(typo);
  ReadEkfOptions(r.Child("ekf"));
  EXPECT_THROW(r.CheckNoUnknownKeys(), InputError);
}

RunConfig SmokeRunConfig(const test::SmokeDataset& d) {
  RunConfig c;
  c.config_path = "<smoke>";
  c.installation = d.options.installation;
  c.imu_noise.arw = 0.24 * kDegPerSqrtHourToRadPerSqrtSec;
  c.imu_noise.vrw = 3.0 * kMPerSecPerSqrtHourToMPerSecPerSqrtSec;
  c.imu_noise.gb_std = 50.0 * kDegPerHourToRadPerSec;
  c.imu_noise.ab_std = 0.02;
  c.imu_noise.gs_std = 1e-4;
  c.imu_noise.as_std = 1e-4;
  c.initial.position_n = d.truth.front().p_imu_n;
  c.initial.static_duration = 4.5;
  c.initial.vehicle_heading = d.truth.front().rpy_vehicle.z();
  return c;
}

TEST(WheelInsFilter, GapIsPredictionOnlyAndCounted) {
  const test::SmokeDataset d = test::MakeSmokeDataset();
  WheelInsFilter f(SmokeRunConfig(d), EkfOptions());
  // Drop 0.3 s of samples in the cruise (a gap longer than max_gap 0.1 s).
  const double gap_begin = 15.0, gap_end = 15.3;
  double last_t = 0.0;
  for (const ImuSample& s : d.imu) {
    if (s.t > gap_begin && s.t < gap_end) continue;
    ImuSample x = s;
    const bool after_gap = last_t <= gap_begin && s.t >= gap_end;
    if (after_gap) x.dt = s.t - last_t;
    f.AddImu(x, after_gap);
    last_t = s.t;
  }
  f.Finish();
  EXPECT_EQ(f.stats().gaps, 1);
  EXPECT_NEAR(f.stats().gap_time, 0.3, 0.006);
  EXPECT_GT(f.stats().wheel.accepted, 50);
  const Vec3 e = f.Vehicle().p_n - d.truth.back().p_wheel_n;
  EXPECT_LT(std::hypot(e.x(), e.y()), 0.01 * d.truth.back().distance);
}

TEST(WheelInsFilter, ZeroWhiteNoiseIsAClearError) {
  const test::SmokeDataset d = test::MakeSmokeDataset();
  for (const bool gyro : {true, false}) {
    RunConfig c = SmokeRunConfig(d);
    c.config_path = "exact.yaml";
    (gyro ? c.imu_noise.arw : c.imu_noise.vrw) = 0.0;
    try {
      WheelInsFilter f(c, EkfOptions());
      ADD_FAILURE() << "zero white noise was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("exact.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find("imu_noise.arw"), std::string::npos) << what;
    }
  }
}

TEST(RunOutputs, WritesTheOriginalColumnsAndReadsBack) {
  const test::SmokeDataset d = test::MakeSmokeDataset();
  const std::string dir = (std::filesystem::temp_directory_path() / "wheelins_ekf_outputs").string();
  EkfOptions o;
  o.output_interval = 0.1;
  WheelInsFilter f(SmokeRunConfig(d), o);
  std::size_t epochs = 0;
  {
    estimation::RunOutputs out(dir);
    f.SetEpochCallback([&](const WheelInsFilter& w) {
      out.Write(FilterEpoch(w));
      ++epochs;
    });
    for (const ImuSample& s : d.imu) f.AddImu(s);
    f.Finish();
    out.Close();
    EXPECT_EQ(out.epochs(), epochs);
  }
  const Trajectory traj = ReadTrajectory(dir + "/traj.txt", TrajectoryFormat::kWheelInsTraj);
  const Trajectory tum = ReadTrajectory(dir + "/vehicle_tum.txt", TrajectoryFormat::kTum);
  ASSERT_EQ(traj.size(), epochs);
  ASSERT_EQ(tum.size(), epochs);
  EXPECT_NEAR(traj.back().t, f.ekf().nav().t, 1e-9);
  EXPECT_LT((traj.back().p_n - f.ekf().nav().p_n).norm(), 1e-5);
  // 100 ms output interval over the 60 s run: 601 epochs (initial included).
  EXPECT_NEAR(static_cast<double>(epochs), 60.0 / o.output_interval + 1, 1.0);
  // imuerror.txt: 13 columns, std.txt: 22 columns (the original's layouts).
  for (const auto& [name, columns] : {std::pair<std::string, int>{"imuerror.txt", 13}, {"std.txt", 22}}) {
    std::ifstream in(dir + "/" + name);
    std::string line;
    std::getline(in, line);
    ASSERT_EQ(line[0], '#');
    std::getline(in, line);
    std::istringstream row(line);
    int n = 0;
    double v;
    while (row >> v) ++n;
    EXPECT_EQ(n, columns) << name;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
