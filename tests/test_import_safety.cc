// The WID importer on garbage (issue 13): impossible DOT values are dropped
// and counted with their file line like the NaN rows, and an IMU that does
// not match the reference (time-alignment correlation below
// AlignmentOptions::min_peak_correlation) is refused with a clear error
// instead of an import with a wrong offset, axle and lever arm.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "synthetic_wid_trial.h"
#include "wheelins/core/error.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/importers/wid_trial.h"
#include "wheelins/importers/xsens_dot.h"

namespace wheelins {
namespace importers {
namespace {

namespace fs = std::filesystem;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("wheelins_import_safety_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// A DOT file (Acc before Gyr, as in the hub files) whose lines 5 and 7 hold
// values beyond any IMU (Acc_X 1e300 m/s^2, Gyr_X 1e20 deg/s) and line 8 the
// largest plausible ones.
TEST(ImportSafety, ImpossibleDotValuesAreDroppedWithTheirLine) {
  const std::string dir = FreshDir("dot");
  const std::string path = dir + "/IMU1.csv";
  const double max_gyro_deg = kMaxPlausibleGyro * kRadToDeg * 0.999;
  std::ostringstream csv;
  csv.precision(17);
  csv << "sep=,\nPacketCounter,SampleTimeFine,Acc_X,Acc_Y,Acc_Z,Gyr_X,Gyr_Y,Gyr_Z,\n";
  const char* rows[] = {"1.0,2.0,9.8,10,0,-20", "1.0,2.0,9.8,10,0,-20", "1e300,2.0,9.8,10,0,-20",
                        "1.0,2.0,9.8,10,0,-20", "1.0,2.0,9.8,1e20,0,-20", nullptr};
  int line = 2;
  std::uint64_t clock = 1000000;
  for (int k = 0; rows[k] != nullptr; ++k) {
    csv << k << "," << clock << "," << rows[k] << ",\n";
    clock += 8333;
    ++line;
  }
  csv << 5 << "," << clock << ",-9999,2.0,9.8," << max_gyro_deg << ",0,-20,\n";
  std::ofstream(path) << csv.str();
  const DotRecording rec = ReadXsensDotCsv(path);
  EXPECT_EQ(rec.drops.impossible, 2);
  EXPECT_EQ(rec.samples.size(), 4u);
  EXPECT_EQ(rec.samples.size() + rec.drops.Total(), static_cast<std::size_t>(rec.rows_read));
  std::vector<int> lines;
  for (const DroppedRow& d : rec.dropped) {
    if (d.reason == "impossible") lines.push_back(d.line);
  }
  EXPECT_EQ(lines, (std::vector<int>{5, 7}));
  for (const ImuSample& s : rec.samples) {
    EXPECT_LE(s.accel.cwiseAbs().maxCoeff(), kMaxPlausibleAccel);
    EXPECT_LE(s.gyro.cwiseAbs().maxCoeff(), kMaxPlausibleGyro);
  }
  EXPECT_TRUE(Contains(Summary(rec), "impossible 2")) << Summary(rec);
}

// Rewrites the Gyr_X/Y/Z of every data row of a DOT file with plausible but
// random rates: the wheel speed no longer follows the reference.
void ScrambleGyro(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> rate(-900.0, 900.0);  // deg/s
  constexpr std::size_t kHeaderLines = 3;  // sep, header, dummy row 0
  constexpr int kGyroFields = 3;           // the last three fields before the trailing comma
  for (std::size_t i = kHeaderLines; i < lines.size(); ++i) {
    std::string& l = lines[i];
    std::size_t cut = l.size() - 1;  // the trailing comma
    for (int k = 0; k < kGyroFields; ++k) cut = l.rfind(',', cut - 1);
    std::ostringstream row;
    row << l.substr(0, cut + 1) << rate(rng) << "," << rate(rng) << "," << rate(rng) << ",";
    l = row.str();
  }
  std::ofstream out(path);
  for (const std::string& l : lines) out << l << "\n";
}

TEST(ImportSafety, AlignmentBelowTheCorrelationThresholdIsRefused) {
  test_support::SyntheticTrialOptions o;
  WidImportOptions options;
  options.kind = ImuKind::kWheel;
  options.radius = o.radius;
  // The clean trial aligns well above the threshold.
  const std::string good_dir = FreshDir("good");
  test_support::WriteSyntheticTrial(good_dir, "IMU1", o);
  const WidImuImport good = ImportWidImu(good_dir, "IMU1", options);
  EXPECT_GT(good.alignment.peak_correlation, options.alignment.min_peak_correlation);
  // The same trial with a gyro that does not follow the reference.
  const std::string bad_dir = FreshDir("bad");
  const test_support::SyntheticTrial bad = test_support::WriteSyntheticTrial(bad_dir, "IMU1", o);
  ScrambleGyro(bad.imu_path);
  try {
    ImportWidImu(bad_dir, "IMU1", options);
    ADD_FAILURE() << "a scrambled gyro was imported";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(Contains(msg, bad.imu_path)) << msg;
    EXPECT_TRUE(Contains(msg, "correlation")) << msg;
    EXPECT_TRUE(Contains(msg, "min_peak_correlation")) << msg;
  }
}

}  // namespace
}  // namespace importers
}  // namespace wheelins
