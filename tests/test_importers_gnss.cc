// importers: the GNSS of a WID-like trial (tests/support/synthetic_wid_trial.h)
// written by WriteWidDataset as a KF-GINS GNSS file (gnss.txt,
// wheelins/core/gnss_io.h) and the config's gnss: section (importers/
// wid_dataset.h): the 5 Hz update epochs only, the documented std, the origin
// of n, and the options that override the std and drop the section.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "support/synthetic_wid_trial.h"
#include "wheelins/core/config.h"
#include "wheelins/core/gnss_io.h"
#include "wheelins/importers/wid_dataset.h"
#include "wheelins/importers/wid_trial.h"

namespace wheelins {
namespace importers {
namespace {

constexpr const char* kImu = "IMU2";
constexpr double kUpdatePeriod = 0.2;  // [s] 20 rows of 0.01 s (wid_gnss.h)

std::string TrialDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/gnss_import_" + name;
  std::filesystem::create_directories(dir);
  return dir;
}

WidImuImport ImportSynthetic(const std::string& dir) {
  test_support::SyntheticTrialOptions o;
  o.drive = 30.0;
  test_support::WriteSyntheticTrial(dir, kImu, o);
  return ImportWidImu(dir, kImu);
}

TEST(WidImportGnss, WritesTheUpdateEpochsAsAKfGinsFile) {
  const std::string dir = TrialDir("default");
  const WidImuImport imp = ImportSynthetic(dir);
  const WidDatasetFiles files = WriteWidDataset(imp, {}, dir + "/dataset");
  const std::vector<GnssFix> fixes = ReadGnssFile(files.gnss);

  // Exactly the reader's update epochs, on the 5 Hz grid (no held rows).
  ASSERT_EQ(fixes.size(), imp.gnss.epochs.size());
  ASSERT_EQ(fixes.size(), imp.reference.size());
  const int rows = imp.gnss.rows_read;
  EXPECT_GE(fixes.size(), static_cast<std::size_t>(0.95 * rows / 20));
  const LocalNed ned(imp.origin);
  double worst_m = 0.0;
  for (std::size_t k = 0; k < fixes.size(); ++k) {
    EXPECT_NEAR(fixes[k].t, imp.gnss.epochs[k].t, 1e-9) << k;
    const double phase = fixes[k].t / kUpdatePeriod;
    EXPECT_NEAR(phase, std::round(phase), 1e-6) << "epoch " << k << " at " << fixes[k].t << " s";
    // Same point as truth.txt's antenna position in n.
    const double d = (ned.ToNed(fixes[k].position) - imp.reference[k].p_wheel_n).norm();
    worst_m = std::max(worst_m, d);
    EXPECT_EQ(fixes[k].std_ned, Vec3(kWidRtkStdHorizontal, kWidRtkStdHorizontal, kWidRtkStdVertical));
  }
  EXPECT_LT(worst_m, 1e-6);

  const ConfigReader root = ConfigReader::Load(files.config);
  ASSERT_TRUE(root.IsMapping("gnss"));
  const ConfigReader gnss = root.Child("gnss");
  EXPECT_EQ(std::filesystem::canonical(gnss.Path("path")), std::filesystem::canonical(files.gnss));
  EXPECT_EQ(gnss.Vector3("lever_arm"), Vec3::Zero());
  const std::vector<double> origin = gnss.Numbers("origin", 3);
  EXPECT_NEAR(origin[0], imp.origin.lat * kRadToDeg, 1e-11);
  EXPECT_NEAR(origin[1], imp.origin.lon * kRadToDeg, 1e-11);
  EXPECT_NEAR(origin[2], imp.origin.h, 1e-6);
  EXPECT_EQ(gnss.Keys(), (std::vector<std::string>{"path", "lever_arm", "origin"}));

  // The rest of the config loads; the GNSS covers the run it configures.
  const RunConfig run = LoadRunConfig(files.config, {"ekf", "gnss"});
  EXPECT_NO_THROW(CheckGnssSpan(fixes, run.imu.start_time, run.imu.end_time, files.gnss));
}

TEST(WidImportGnss, OptionsOverrideTheStdAndDropTheSection) {
  const std::string dir = TrialDir("options");
  const WidImuImport imp = ImportSynthetic(dir);
  WidDatasetOptions o;
  o.gnss_std = Vec3(0.01, 0.015, 0.03);
  o.gnss_section = false;
  const WidDatasetFiles files = WriteWidDataset(imp, o, dir + "/dataset");
  const std::vector<GnssFix> fixes = ReadGnssFile(files.gnss);  // still written
  ASSERT_FALSE(fixes.empty());
  for (const GnssFix& f : fixes) EXPECT_EQ(f.std_ned, o.gnss_std);
  EXPECT_FALSE(ConfigReader::Load(files.config).Has("gnss"));
  EXPECT_NO_THROW(LoadRunConfig(files.config, {"ekf"}));  // no gnss section to accept
}

TEST(WidImportGnss, ABadStdIsRefusedNamingTheFile) {
  const std::string dir = TrialDir("bad_std");
  const WidImuImport imp = ImportSynthetic(dir);
  WidDatasetOptions o;
  o.gnss_std = Vec3(0.01, 0.0, 0.03);
  try {
    WriteWidDataset(imp, o, dir + "/dataset");
    FAIL() << "a zero std was written";
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("gnss.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("std_east"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace importers
}  // namespace wheelins
