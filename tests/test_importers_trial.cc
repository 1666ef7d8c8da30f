// importers: a whole WID-like trial (tests/support/synthetic_wid_trial.h)
// through ImportWidImu and WriteWidDataset: the standstill found from the IMU
// when the reference creeps first (issue 12, failure 2), the reference
// quality checks (failure 4) and the file line named by the gap warning
// (failure 1).
#include <gtest/gtest.h>
#include <glog/logging.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "support/synthetic_wid_trial.h"
#include "wheelins/core/config.h"
#include "wheelins/importers/import_checks.h"
#include "wheelins/importers/wid_dataset.h"
#include "wheelins/importers/wid_trial.h"

namespace wheelins {
namespace importers {
namespace {

using test_support::SyntheticTrial;
using test_support::SyntheticTrialOptions;
using test_support::WriteSyntheticTrial;

constexpr const char* kImu = "IMU2";

// Collects the glog WARNING messages logged while it exists.
class WarningLog : public google::LogSink {
 public:
  WarningLog() { google::AddLogSink(this); }
  ~WarningLog() override { google::RemoveLogSink(this); }
  void send(google::LogSeverity severity, const char*, const char*, int,
            const google::LogMessageTime&, const char* message, size_t length) override {
    if (severity != google::GLOG_WARNING) return;
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.emplace_back(message, length);
  }
  bool Contains(const std::string& text) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::string& m : messages_)
      if (m.find(text) != std::string::npos) return true;
    return false;
  }
  std::string All() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string s;
    for (const std::string& m : messages_) s += m + "\n";
    return s;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
};

std::string TrialDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/robust_import_" + name;
  std::filesystem::create_directories(dir);
  return dir;
}

const ImportCheck* Find(const std::vector<ImportCheck>& checks, const std::string& name) {
  for (const ImportCheck& c : checks)
    if (c.name == name) return &c;
  return nullptr;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A gap while driving: the warning names the file line of the first row
// after it (the kept-row index differs: sep line, header, dummy row 0).
TEST(WidTrialImport, GapWarningNamesTheFileLine) {
  SyntheticTrialOptions o;
  o.gap_begin = 30.0;
  o.gap_length = 1.5;
  const std::string dir = TrialDir("gap");
  const SyntheticTrial trial = WriteSyntheticTrial(dir, kImu, o);
  ASSERT_EQ(trial.gap_lines.size(), 1u);
  WarningLog log;
  const WidImuImport imp = ImportWidImu(dir, kImu);
  ASSERT_EQ(imp.imu.gaps.size(), 1u);
  EXPECT_TRUE(log.Contains("line " + std::to_string(trial.gap_lines[0]) + ": gap of"))
      << "expected line " << trial.gap_lines[0] << " in:\n" << log.All();
}

// The reference creeps 0.3 m before the IMU's first sample; the IMU rests
// for its first 6.6 s. The config gets the IMU's standstill, and the
// disagreement with the reference is a failed, logged check.
TEST(WidTrialImport, StandstillFromTheImuWhenTheReferenceCreepsFirst) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SyntheticTrialOptions o;
    o.seed = seed;
    o.imu_start = 1.0;
    o.motion_start = 7.6;
    o.creep_distance = 0.3;
    o.creep_end = 0.8;
    const std::string dir = TrialDir("creep" + std::to_string(seed));
    WriteSyntheticTrial(dir, kImu, o);
    WarningLog log;
    const WidImuImport imp = ImportWidImu(dir, kImu);
    const double rest = o.motion_start - o.imu_start;
    const WidDatasetFiles files = WriteWidDataset(imp, {}, dir + "/dataset");
    // gnss: the section of the GNSS measurement (issue 19), not wheelins_core's.
    const RunConfig run = LoadRunConfig(files.config, {"ekf", "gnss"});
    EXPECT_GT(run.initial.static_duration, rest - 2.0 * estimation::kStandstillWindow) << seed;
    EXPECT_LE(run.initial.static_duration, rest) << seed;
    EXPECT_NE(Summary(imp).find("FAIL standstill"), std::string::npos) << Summary(imp);
    EXPECT_TRUE(log.Contains("standstill")) << log.All();
  }
}

// The standstill read from the IMU ends within a window of the true start
// of motion, whatever the reference does; a trial that starts rolling has
// none.
TEST(WheelGeometry, ImuStandstillAtStart) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SyntheticTrialOptions o;
    o.seed = seed;
    o.imu_start = 0.5 * seed;
    o.motion_start = 5.0 + seed;
    o.gyro_bias_deg = Vec3(2.0, -3.0, 1.5) * (0.5 + 0.5 * seed);  // |b| up to 7.8 deg/s
    const std::string dir = TrialDir("still" + std::to_string(seed));
    WriteSyntheticTrial(dir, kImu, o);
    const WidImuImport imp = ImportWidImu(dir, kImu);
    const double rest = o.motion_start - o.imu_start;
    ASSERT_TRUE(imp.imu_standstill.found) << seed;
    EXPECT_GT(imp.imu_standstill.end, rest - 2.0 * estimation::kStandstillWindow) << seed;
    EXPECT_LE(imp.imu_standstill.end, rest) << seed;
    EXPECT_NEAR((imp.imu_standstill.gyro_bias * kRadToDeg - o.gyro_bias_deg).norm(), 0.0, 0.1);
  }
  SyntheticTrialOptions rolling;
  rolling.imu_start = 12.0;  // the wheel rolls from 8 s
  const std::string dir = TrialDir("rolling");
  WriteSyntheticTrial(dir, kImu, rolling);
  WarningLog log;
  const WidImuImport imp = ImportWidImu(dir, kImu);
  EXPECT_FALSE(imp.imu_standstill.found);
  EXPECT_NE(Summary(imp).find("FAIL standstill"), std::string::npos);
}

// A clean trial passes every check (no false alarm), over several seeds,
// both axle directions, and the summary lists the checks.
TEST(WidTrialImport, CleanTrialPassesEveryCheck) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SyntheticTrialOptions o;
    o.seed = seed;
    o.stop_begin = 30.0;
    o.axle = seed % 2 ? AxleDirection::kRight : AxleDirection::kLeft;
    const std::string dir = TrialDir("clean" + std::to_string(seed));
    WriteSyntheticTrial(dir, kImu, o);
    const WidImuImport imp = ImportWidImu(dir, kImu);
    EXPECT_NEAR(imp.alignment.offset, -o.imu_start, 0.02) << seed;
    const std::string summary = Summary(imp);
    EXPECT_NE(summary.find("checks"), std::string::npos) << summary;
    EXPECT_EQ(summary.find("FAIL"), std::string::npos) << summary;
    const WidDatasetFiles files = WriteWidDataset(imp, {}, dir + "/dataset");
    EXPECT_NE(ReadAll(files.summary).find("checks"), std::string::npos);
  }
}

// The dataset's text files on a full disk (each a symlink to /dev/full) and
// an output folder under a regular file: an InputError naming the file (or
// folder) and the system's reason, never a silent half-written dataset
// (config.yaml and import_summary.txt were written unchecked).
TEST(WidTrialImport, UnwritableOutputIsAnErrorNamingTheFile) {
  SyntheticTrialOptions o;
  o.stop_begin = 30.0;
  const std::string dir = TrialDir("unwritable");
  WriteSyntheticTrial(dir, kImu, o);
  const WidImuImport imp = ImportWidImu(dir, kImu);
  const auto expect_error = [&](const std::string& out, const std::string& named,
                                const std::string& reason) {
    try {
      WriteWidDataset(imp, {}, out);
      ADD_FAILURE() << out << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  };
  if (std::filesystem::exists("/dev/full")) {
    for (const char* name : {"config.yaml", "import_summary.txt"}) {
      const std::string out = dir + "/full_" + name;
      std::filesystem::remove_all(out);
      std::filesystem::create_directories(out);
      std::filesystem::create_symlink("/dev/full", out + "/" + name);
      expect_error(out, out + "/" + name, "No space left on device");
    }
  }
  const std::string file = dir + "/a_file";
  std::ofstream(file) << "not a folder\n";
  expect_error(file + "/dataset", file + "/dataset", "Not a directory");
}

// The reference moves 11 m in steps of 4.9 m per 0.2 s while the wheel stands.
SyntheticTrialOptions JumpingReference() {
  SyntheticTrialOptions o;
  o.stop_begin = 30.0;
  o.jump_steps = {4.9, 4.9, 1.2};
  return o;
}

TEST(WidTrialImport, ReferenceMovingWhileTheWheelStandsIsReported) {
  const std::string dir = TrialDir("jumps");
  WriteSyntheticTrial(dir, kImu, JumpingReference());
  WarningLog log;
  const WidImuImport imp = ImportWidImu(dir, kImu);
  EXPECT_TRUE(log.Contains("reference_at_rest")) << log.All();
  WriteWidDataset(imp, {}, dir + "/dataset");
  EXPECT_NE(ReadAll(dir + "/dataset/import_summary.txt").find("FAIL reference_at_rest"),
            std::string::npos);
}

TEST(ImportChecks, ReferenceAtRestFigures) {
  const SyntheticTrialOptions o = JumpingReference();
  const std::string dir = TrialDir("jumps_figures");
  WriteSyntheticTrial(dir, kImu, o);
  const WidImuImport imp = ImportWidImu(dir, kImu);
  EXPECT_NEAR(imp.reference_at_rest.largest_step, 4.9, 0.1);
  EXPECT_NEAR(imp.reference_at_rest.displacement, 11.0, 0.3);
  EXPECT_GT(imp.reference_at_rest.time, o.stop_length - 1.0);
}

// The wheel's true radius is 25 % larger than the configured 0.29 m.
TEST(WidTrialImport, ImpliedRadiusFarFromTheConfiguredOneIsReported) {
  SyntheticTrialOptions o;
  o.radius = 0.29 * 1.25;
  const std::string dir = TrialDir("radius");
  WriteSyntheticTrial(dir, kImu, o);
  WarningLog log;
  const WidImuImport imp = ImportWidImu(dir, kImu);  // configured radius 0.29
  EXPECT_NE(Summary(imp).find("FAIL radius"), std::string::npos) << Summary(imp);
  EXPECT_TRUE(log.Contains("radius")) << log.All();
  // Configured with the true radius, the same data pass.
  WidImportOptions right;
  right.radius = o.radius;
  const std::string summary = Summary(ImportWidImu(dir, kImu, right));
  EXPECT_NE(summary.find("ok   radius"), std::string::npos) << summary;
}

// The sensor clock runs 0.8 % fast: the two halves of the alignment differ
// by about 0.3 s.
TEST(WidTrialImport, AlignmentHalvesThatDisagreeAreReported) {
  SyntheticTrialOptions o;
  o.clock_drift = 0.008;
  const std::string dir = TrialDir("drift");
  WriteSyntheticTrial(dir, kImu, o);
  WarningLog log;
  const WidImuImport imp = ImportWidImu(dir, kImu);
  EXPECT_GT(std::abs(imp.alignment.HalfDifference()), 0.2);
  EXPECT_NE(Summary(imp).find("FAIL alignment_halves"), std::string::npos) << Summary(imp);
  EXPECT_TRUE(log.Contains("alignment_halves")) << log.All();
}

// The chassis mount fit: a correlation of 0.24-0.65 is reported, 0.95 not.
TEST(ImportChecks, BodyMountFitCorrelation) {
  WidImuImport imp;
  imp.kind = ImuKind::kBody;
  imp.body_mount.valid = true;
  for (double r : {0.24, 0.5, 0.65}) {
    imp.body_mount.fit_correlation = r;
    const std::vector<ImportCheck> checks = CheckImport(imp, 0.29);
    const ImportCheck* c = Find(checks, "body_mount_fit");
    ASSERT_NE(c, nullptr);
    EXPECT_FALSE(c->ok) << r;
  }
  imp.body_mount.fit_correlation = 0.95;
  const std::vector<ImportCheck> good = CheckImport(imp, 0.29);
  const ImportCheck* c = Find(good, "body_mount_fit");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->ok);
}

}  // namespace
}  // namespace importers
}  // namespace wheelins
