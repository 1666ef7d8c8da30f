// The import checks and the IMU standstill on the real WID recordings
// (../shared/data/wid or WHEELINS_WID_DIR; skipped with a message when
// absent): the recordings pass, and copies cut from them with the defects of
// issue 12 (a reference that creeps before the IMU's first sample, a
// reference that jumps 11 m in steps of 4.9 m while the wheel stands) are
// reported. The copies go to the test's temporary folder, never the tree.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/conventions.h"
#include "wheelins/importers/wid_dataset.h"
#include "support/wid_dir.h"
#include "wheelins/importers/wid_trial.h"

namespace wheelins {
namespace importers {
namespace {

using test_support::WidDir;

constexpr double kMetresPerDegLat = 110900.0;  // at 32.8 deg N (approximate is enough)

// A copy of <trial>/<imu>.csv and of GNSS.csv with each data row's position
// moved by shift(row) = (north, east) [m].
std::string CutTrial(const std::string& trial, const std::string& imu, const std::string& name,
                     const std::function<std::pair<double, double>(int)>& shift) {
  const std::string dir = ::testing::TempDir() + "/robust_import_wid_" + name;
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(WidDir() + "/" + trial + "/" + imu + ".csv", dir + "/" + imu + ".csv",
                             std::filesystem::copy_options::overwrite_existing);
  std::ifstream in(WidDir() + "/" + trial + "/GNSS.csv");
  std::ofstream out(dir + "/GNSS.csv");
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  for (int row = 0; std::getline(in, line); ++row) {
    const std::size_t a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
    const double lat = std::stod(line.substr(a + 1, b - a - 1));
    const double lon = std::stod(line.substr(b + 1, c - b - 1));
    const auto [dn, de] = shift(row);
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.10f,%.10f", lat + dn / kMetresPerDegLat,
                  lon + de / (kMetresPerDegLat * std::cos(lat * kDegToRad)));
    out << line.substr(0, a + 1) << buf << line.substr(c) << "\n";
  }
  return dir;
}

TEST(WidChecks, RecordingsPassTheirChecks) {
  SKIP_WITHOUT_WID();
  for (const char* trial : {"trial02", "trial04", "trial08"}) {
    for (const char* imu : {"IMU2", "IMU3", "CAR"}) {
      const WidImuImport imp = ImportWidImu(WidDir() + "/" + trial, imu);
      const std::string s = Summary(imp);
      EXPECT_NE(s.find("checks"), std::string::npos);
      const bool low_fit = std::string(trial) == "trial04" && std::string(imu) == "CAR";
      // trial04's chassis mount fit correlates 0.50 (docs/wid.md).
      EXPECT_EQ(s.find("FAIL body_mount_fit") != std::string::npos, low_fit) << trial << imu << s;
      if (!low_fit) {
        EXPECT_EQ(s.find("FAIL"), std::string::npos) << trial << " " << imu << "\n" << s;
      }
      EXPECT_GT(imp.static_end_sensor - imp.imu.samples.front().t, 9.0) << trial << " " << imu;
    }
  }
}

// trial02 IMU2 with the reference creeping 0.3 m north over its first 0.2 s,
// before the IMU's first sample (t_ref 0.29 s): the standstill (14 s) comes
// from the IMU and is written; the disagreement fails the standstill check.
TEST(WidChecks, ReferenceCreepingBeforeTheImu) {
  SKIP_WITHOUT_WID();
  const std::string dir = CutTrial("trial02", "IMU2", "creep", [](int row) {
    return std::make_pair(0.3 * std::min(1.0, row / 20.0), 0.0);
  });
  const WidImuImport imp = ImportWidImu(dir, "IMU2");
  const WidDatasetFiles files = WriteWidDataset(imp, {}, dir + "/dataset");
  // gnss: the section of the GNSS measurement (issue 19), not wheelins_core's.
  const RunConfig run = LoadRunConfig(files.config, {"ekf", "gnss"});
  EXPECT_GT(run.initial.static_duration, 12.0);
  EXPECT_NE(Summary(imp).find("FAIL standstill"), std::string::npos) << Summary(imp);
}

// trial08 IMU2: during its stop at t_ref 57-61 s the reference jumps east by
// 4.9, 4.9 and 1.2 m at three consecutive update epochs (0.2 s apart).
TEST(WidChecks, ReferenceJumpingWhileTheWheelStands) {
  SKIP_WITHOUT_WID();
  const std::string dir = CutTrial("trial08", "IMU2", "jumps", [](int row) {
    const double east = row >= 5840 ? 11.0 : row >= 5820 ? 9.8 : row >= 5800 ? 4.9 : 0.0;
    return std::make_pair(0.0, east);
  });
  const WidImuImport imp = ImportWidImu(dir, "IMU2");
  EXPECT_NE(Summary(imp).find("FAIL reference_at_rest"), std::string::npos) << Summary(imp);
  const WidImuImport clean = ImportWidImu(WidDir() + "/trial08", "IMU2");
  EXPECT_EQ(Summary(clean).find("FAIL"), std::string::npos) << Summary(clean);
}

}  // namespace
}  // namespace importers
}  // namespace wheelins
