// Issue 21, item 3: a gap in a file read through an original Wheel-INS
// config (binary IMU, IMU x along the axle, i2Nav-WHU/Wheel-INS YAML; docs/
// config.md "Original Wheel-INS layout") is handled as in the native layout:
// the reader flags it (max_gap 0.1 s, dt from the timestamps whatever
// `imudatarate` says), the EKF re-acquires the attitude about the axle and
// the speed, and the error it adds is the native run's.
//
// Each case cuts the same interval out of the same data, writes the cut
// file as the original layout reads it, and compares the extra final
// horizontal error (gapped run against the whole run, each in its own
// layout) with the native run's. The two paths differ only in what the
// original layout fixes (docs/ekf.md "Original-layout configs"): a one-
// second static alignment, no Earth rate, yaw 0 at the start; hence a margin.
//
// (a) The simulated smoke route (data/smoke/simulation.yaml, MEMS errors),
//     whose dataset writer emits both configs for one binary file; the
//     original run is repeated with `imudatarate` at a rate the file does not
//     have (a user who kept the original's 200 Hz): the result must not move.
// (b) The WID rear hubs of trial02 (skipped with a message without
//     ../shared/data/wid, tests/support/wid_dir.h), imported as
//     wheelins_import_wid does, rotated into the original layout (axle on +x
//     pointing right; a left wheel turned 180 deg about its z axis, which
//     negates the mounting pitch), a 1.58 s gap cut while driving 90 s in,
//     with the importer's mounting angles, and again with MisalignAngle 0 in
//     the original config against mount 0 in the native one. The testers'
//     figures of issue 21 (3.0 / 2.6 % of the distance against 0.34 / 0.29 %)
//     are of the second kind: a hub mount of 0.8-1.1 deg left at zero costs
//     4-22 m after the gap in either layout (docs/ekf.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/gap_runs.h"
#include "support/wid_dir.h"
#include "wheelins/core/config.h"
#include "wheelins/core/io.h"
#include "wheelins/ekf/ekf_options.h"
#include "wheelins/importers/wid_dataset.h"
#include "wheelins/importers/wid_trial.h"
#include "wheelins/simulator/dataset_writer.h"
#include "wheelins/simulator/simulation.h"
#include "wheelins/simulator/simulation_config.h"

namespace wheelins {
namespace ekf {
namespace {

using test_support::WidDir;

// The original run's extra error may exceed the native run's by this
// fraction of the distance driven in the gap plus a floor (measured on the
// WID hubs: -0.6 .. +0.33 m for 5-6 m driven in the gap; a lost
// re-acquisition costs 4-22 m).
constexpr double kMarginOfGapDistance = 0.1;
constexpr double kMarginFloor = 0.5;  // [m]
constexpr double kMinSpeed = 2.0;     // [m/s] the cut is while driving
constexpr double kSettle = 2.0;       // [s] of driving after the cut
constexpr double kWidGap = 1.58;      // [s] the testers' gap
constexpr double kWidGapAt = 90.0;    // [s] after start_time
constexpr double kSmokeGap = 1.5;     // [s]
constexpr double kSmokeMinSpeed = 1.0;  // [m/s] the smoke route drives at about 1.5 m/s
constexpr double kSmokeSearchFrom = 0.4;  // fraction of the record
constexpr double kWrongRate = 200.0;  // [Hz] the original's shipped imudatarate
constexpr double kSameRun = 1e-9;     // [m] a rate that must not enter the run

std::string TempDir(const std::string& name) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("wheelins_test_ekf_original_layout_gaps_" + name))
          .string();
  std::filesystem::create_directories(dir);
  return dir;
}

// The samples with t in (t_begin, t_begin + duration] removed (as written
// to a file: the reader recomputes dt and flags the gap).
ImuSeries Cut(const ImuSeries& in, double t_begin, double duration) {
  ImuSeries out;
  for (const ImuSample& s : in) {
    if (!(s.t > t_begin && s.t <= t_begin + duration)) out.push_back(s);
  }
  return out;
}

// A run through the file reader: the gap flags come from ReadImu.
test::RunTrack RunFile(RunConfig config, const std::string& imu_path) {
  config.imu.path = imu_path;
  const ImuData data = ReadImu(config.imu);
  test::FlaggedImu flagged = test::Unflagged(data.samples);
  for (std::size_t i = 0; i < data.samples.size(); ++i) flagged.after_gap[i] = data.AfterGap(i);
  EkfOptions options;
  options.mode = estimation::Mode::kWheelImu;
  options.mode_auto = false;
  return test::RunFilter(config, options, flagged);
}

struct PairResult {
  double extra = 0.0;  // [m] final horizontal, gapped run against the whole run
  test::RunTrack gapped;
};

PairResult ExtraError(const RunConfig& config, const std::string& whole_path,
                      const std::string& cut_path) {
  PairResult r;
  const test::RunTrack whole = RunFile(config, whole_path);
  r.gapped = RunFile(config, cut_path);
  r.extra = test::FinalHorizontalDifference(r.gapped, whole);
  return r;
}

void ExpectOneHandledGap(const PairResult& r, const std::string& what) {
  EXPECT_EQ(r.gapped.stats.gaps, 1) << what;
  EXPECT_EQ(r.gapped.stats.reacquisitions, 1) << what;
  EXPECT_FALSE(r.gapped.stats.Diverged()) << what;
}

TEST(EkfOriginalLayoutGaps, SmokeRouteGapCostsWhatTheNativeRunPays) {
  const simulator::SimulationConfig sim = simulator::LoadSimulationConfig(
      std::string(WHEELINS_SOURCE_DIR) + "/data/smoke/simulation.yaml");
  const std::string dir = TempDir("smoke");
  const simulator::Dataset d = simulator::Simulate(sim);
  simulator::WriteDataset(sim, d, dir);
  const RunConfig native = LoadRunConfig(dir + "/wheel_imu.yaml");
  RunConfig original = LoadRunConfig(dir + "/wheelins_original.yaml");
  ASSERT_TRUE(original.original_layout);
  ASSERT_FALSE(native.original_layout);
  ASSERT_EQ(native.imu.path, original.imu.path) << "one binary file for both layouts";

  const ImuSeries imu = ReadImu(native.imu).samples;
  const double t_from = imu.front().t + kSmokeSearchFrom * (imu.back().t - imu.front().t);
  const double t_gap =
      test::FindMovingStart(imu, native.installation, t_from, kSmokeMinSpeed, kSmokeGap + kSettle);
  ASSERT_FALSE(std::isnan(t_gap)) << "no drive to cut on the smoke route";
  const double d_gap = test::DistanceDriven(imu, native.installation, t_gap, kSmokeGap);
  const std::string cut_path = dir + "/wheel_imu_cut.bin";
  WriteWheelInsImuBinary(cut_path, Cut(ReadWheelInsImuBinaryRaw(native.imu.path), t_gap, kSmokeGap));

  const PairResult n = ExtraError(native, native.imu.path, cut_path);
  const PairResult o = ExtraError(original, original.imu.path, cut_path);
  original.imu.rate = kWrongRate == sim.imu_rate ? 2.0 * kWrongRate : kWrongRate;
  const PairResult o_rate = ExtraError(original, original.imu.path, cut_path);
  std::printf("smoke: gap %.1f s at t = %.1f s (%.2f m driven): extra final error native %.3f m, "
              "original layout %.3f m, original with imudatarate %.0f Hz %.3f m\n",
              kSmokeGap, t_gap, d_gap, n.extra, o.extra, original.imu.rate, o_rate.extra);
  ExpectOneHandledGap(n, "native");
  ExpectOneHandledGap(o, "original layout");
  EXPECT_LE(o.extra, n.extra + kMarginOfGapDistance * d_gap + kMarginFloor);
  // imudatarate is the nominal rate of the warning only: dt comes from the
  // timestamps (the original program's too, below its 0.1 s limit).
  EXPECT_NEAR(o_rate.extra, o.extra, kSameRun);
  EXPECT_NEAR(test::FinalHorizontalDifference(o_rate.gapped, o.gapped), 0.0, kSameRun);
}

// The native WID dataset rewritten in the original layout (see the header).
struct OriginalFiles {
  std::string whole_config;
  std::string cut_config;
};

std::string Vec(const Vec3& v) {
  std::ostringstream os;
  os.precision(17);
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

OriginalFiles WriteOriginalLayout(const RunConfig& native, const ImuSeries& native_imu,
                                  double t_gap, double duration, bool zero_mount,
                                  const std::string& dir) {
  const WheelInstallation& w = native.installation;
  const bool left = w.axle == AxleDirection::kLeft;
  // b' = F w0: the axle on +x pointing right (F = Rz(180 deg) for a left wheel).
  const Mat3 F = left ? Vec3(-1.0, -1.0, 1.0).asDiagonal().toDenseMatrix() : Mat3::Identity();
  const Mat3 C_bp_b = F * w.C_w0_b;
  ImuSeries rotated;
  rotated.reserve(native_imu.size());
  for (ImuSample s : native_imu) {
    s.t += native.imu.time_offset;  // the original has no time offset: the file in one clock
    s.gyro = C_bp_b * s.gyro;
    s.accel = C_bp_b * s.accel;
    rotated.push_back(s);
  }
  WriteWheelInsImuBinary(dir + "/imu.bin", rotated);
  WriteWheelInsImuBinary(dir + "/imu_cut.bin", Cut(rotated, t_gap, duration));
  // F Rz(psi) Ry(theta) F^T = Rz(psi) Ry(-theta) for F = Rz(pi).
  const double pitch = zero_mount ? 0.0 : (left ? -1.0 : 1.0) * w.mount_pitch * kRadToDeg;
  const double heading = zero_mount ? 0.0 : w.mount_heading * kRadToDeg;
  const ImuNoise& n = native.imu_noise;
  OriginalFiles out;
  for (const char* which : {"whole", "cut"}) {
    std::ostringstream y;
    y.precision(17);
    y << "imupath: \"" << (std::string(which) == "whole" ? "imu.bin" : "imu_cut.bin") << "\"\n"
      << "outputpath: \"./\"\nimudatalen: 7\nimudatarate: " << kWrongRate << "\n"
      << "starttime: " << native.imu.start_time << "\nendtime: " << native.imu.end_time << "\n"
      << "initposstd: " << Vec(native.initial.position_std) << "\n"
      << "initvelstd: " << Vec(native.initial.velocity_std) << "\n"
      << "initattstd: " << Vec(native.initial.attitude_std * kRadToDeg) << "\n"
      << "imunoise:\n  arw: " << n.arw / kDegPerSqrtHourToRadPerSqrtSec
      << "\n  vrw: " << n.vrw / kMPerSecPerSqrtHourToMPerSecPerSqrtSec
      << "\n  gbstd: " << n.gb_std / kDegPerHourToRadPerSec
      << "\n  abstd: " << n.ab_std / kMilliGalToMPerSec2 << "\n  gsstd: " << n.gs_std / kPpm
      << "\n  asstd: " << n.as_std / kPpm << "\n  corrtime: " << n.corr_time / kSecondsPerHour
      << "\nMisalignAngle: " << Vec(Vec3(0.0, pitch, heading))
      << "\nWheelLA: " << Vec(C_bp_b * w.lever_arm_b)
      << "\nODO_std: " << Vec(native.wheel_speed_std) << "\nODO_dt: " << native.update_interval
      << "\nWheel_Radius: " << w.wheel_radius
      << "\nifCompVel: " << (native.wheel_speed_gyro_compensation ? "true" : "false") << "\n";
    const std::string path = dir + "/original_" + which + ".yaml";
    std::ofstream(path) << y.str();
    (std::string(which) == "whole" ? out.whole_config : out.cut_config) = path;
  }
  return out;
}

TEST(EkfOriginalLayoutGaps, WidRearHubGapCostsWhatTheNativeRunPays) {
  SKIP_WITHOUT_WID();
  for (const char* imu_name : {"IMU2", "IMU4"}) {
    const std::string dir = TempDir(std::string("wid_trial02") + imu_name);
    const importers::WidImuImport imp = importers::ImportWidImu(WidDir() + "/trial02", imu_name);
    const importers::WidDatasetFiles files =
        importers::WriteWidDataset(imp, importers::WidDatasetOptions(), dir);
    const ConfigReader root = ConfigReader::Load(files.config);
    // gnss: the section of the GNSS measurement (issue 19), not wheelins_core's.
    const RunConfig native = LoadRunConfig(root, {"ekf", "gnss"});
    const ImuSeries raw = ReadWheelInsImuBinaryRaw(native.imu.path);
    const ImuSeries imu = ReadImu(native.imu).samples;  // reference clock
    const double t_gap = test::FindMovingStart(imu, native.installation,
                                               native.imu.start_time + kWidGapAt, kMinSpeed,
                                               kWidGap + kSettle);
    ASSERT_FALSE(std::isnan(t_gap)) << imu_name << ": no drive to cut";
    const double d_gap = test::DistanceDriven(imu, native.installation, t_gap, kWidGap);
    // The native cut file, in the sensor clock of imu.bin.
    const std::string native_cut = dir + "/imu_cut.bin";
    WriteWheelInsImuBinary(native_cut, Cut(raw, t_gap - native.imu.time_offset, kWidGap));

    for (const bool zero_mount : {false, true}) {
      RunConfig nat = native;
      if (zero_mount) {
        nat.installation.mount_pitch = 0.0;
        nat.installation.mount_heading = 0.0;
      }
      const std::string odir = dir + (zero_mount ? "/original_mount0" : "/original");
      std::filesystem::create_directories(odir);
      const OriginalFiles of = WriteOriginalLayout(native, raw, t_gap, kWidGap, zero_mount, odir);
      const RunConfig orig_whole = LoadRunConfig(of.whole_config);
      const RunConfig orig_cut = LoadRunConfig(of.cut_config);
      ASSERT_TRUE(orig_whole.original_layout);
      const PairResult n = ExtraError(nat, nat.imu.path, native_cut);
      const PairResult o = ExtraError(orig_whole, orig_whole.imu.path, orig_cut.imu.path);
      std::printf("trial02 %s%s: gap %.2f s at t = %.1f s (%.2f m driven): extra final error "
                  "native %.2f m, original layout %.2f m\n",
                  imu_name, zero_mount ? " (mount 0 in both)" : "", kWidGap, t_gap, d_gap, n.extra,
                  o.extra);
      const std::string what = std::string(imu_name) + (zero_mount ? " mount 0" : "");
      ExpectOneHandledGap(n, "native " + what);
      ExpectOneHandledGap(o, "original layout " + what);
      EXPECT_LE(o.extra, n.extra + kMarginOfGapDistance * d_gap + kMarginFloor) << what;
      EXPECT_GE(o.extra, n.extra - kMarginOfGapDistance * d_gap - kMarginFloor) << what;
    }
  }
}

}  // namespace
}  // namespace ekf
}  // namespace wheelins
