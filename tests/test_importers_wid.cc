// importers on the real WID recordings (../shared/data/wid, or the folder
// named by WHEELINS_WID_DIR): every file of the three trials imports, every
// malformed row is counted, and the time alignment recovers the offsets of
// the dataset's README within 0.1 s. Skipped, with a message, when the
// recordings are absent (they are not part of the project: no licence).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "support/wid_dir.h"
#include "wheelins/importers/wid_trial.h"

namespace wheelins {
namespace importers {
namespace {

using test_support::WidDir;

// The README's offsets L (t_gnss = t_dot - L), "confirmed by two other
// estimators ... about +-0.05 s".
struct ReadmeOffset {
  const char* trial;
  const char* imu;
  double offset;
};
constexpr ReadmeOffset kReadmeOffsets[] = {
    {"trial02", "IMU1", -0.27}, {"trial02", "IMU2", -0.28}, {"trial02", "IMU3", -0.23},
    {"trial02", "IMU4", -0.26}, {"trial04", "IMU1", -7.36}, {"trial04", "IMU2", -7.32},
    {"trial04", "IMU3", -5.93}, {"trial04", "IMU4", -5.94}, {"trial08", "IMU1", -0.18},
    {"trial08", "IMU2", -0.12}, {"trial08", "IMU3", +0.07}, {"trial08", "IMU4", +0.10}};
constexpr double kOffsetTolerance = 0.1;   // [s] the requirement
constexpr double kMinPeakCorrelation = 0.9;
constexpr double kMaxHalfDifference = 0.15;  // [s] README: halves differ by up to 0.1 s
// README: rolling radius about 0.29 m (wheel distance within 1 % of GNSS).
constexpr double kNominalRadius = 0.29;
constexpr double kRadiusTolerance = 0.03 * kNominalRadius;

TEST(WidRecordings, AlignmentRecoversTheReadmeOffsets) {
  SKIP_WITHOUT_WID();
  for (const ReadmeOffset& r : kReadmeOffsets) {
    const WidImuImport imp = ImportWidImu(WidDir() + "/" + r.trial, r.imu);
    const AlignmentResult& a = imp.alignment;
    std::cout << r.trial << " " << r.imu << ": L = " << a.offset << " s (README " << r.offset
              << "), peak " << a.peak_correlation << ", halves " << a.offset_first_half << " / "
              << a.offset_second_half << ", implied radius " << imp.implied_radius.radius
              << " m, heading " << imp.heading.heading * kRadToDeg << " deg\n";
    EXPECT_NEAR(a.offset, r.offset, kOffsetTolerance) << r.trial << " " << r.imu;
    EXPECT_GT(a.peak_correlation, kMinPeakCorrelation) << r.trial << " " << r.imu;
    EXPECT_LT(std::abs(a.HalfDifference()), kMaxHalfDifference) << r.trial << " " << r.imu;
    EXPECT_EQ(imp.kind, ImuKind::kWheel);
    EXPECT_EQ(imp.axle.axis, 2) << "README: the wheel spins about the DOT z axis";
    EXPECT_NEAR(imp.implied_radius.radius, kNominalRadius, kRadiusTolerance);
    EXPECT_TRUE(imp.heading.found);
  }
}

TEST(WidRecordings, SidesAreOppositeForIMU12AndIMU34) {
  SKIP_WITHOUT_WID();
  // README: IMU1 and IMU2 turn one way, IMU3 and IMU4 the other.
  for (const char* trial : {"trial02", "trial04", "trial08"}) {
    const std::string dir = WidDir() + "/" + trial;
    const AxleDirection d1 = ImportWidImu(dir, "IMU1").axle.direction;
    EXPECT_EQ(ImportWidImu(dir, "IMU2").axle.direction, d1) << trial;
    EXPECT_NE(ImportWidImu(dir, "IMU3").axle.direction, d1) << trial;
    EXPECT_NE(ImportWidImu(dir, "IMU4").axle.direction, d1) << trial;
  }
}

TEST(WidRecordings, EveryFileImportsAndEveryBadRowIsCounted) {
  SKIP_WITHOUT_WID();
  const char* names[] = {"IMU1", "IMU2", "IMU3", "IMU4", "IMU1_radial", "IMU2_radial",
                         "IMU3_radial", "IMU4_radial", "CAR"};
  for (const char* trial : {"trial02", "trial04", "trial08"}) {
    for (const char* name : names) {
      const WidImuImport imp = ImportWidImu(WidDir() + "/" + trial, name);
      const DotRecording& rec = imp.recording;
      std::cout << trial << " " << name << ": " << rec.rows_read << " rows, dropped "
                << rec.drops.Total() << " (dummy " << rec.drops.dummy_zero << ", non_finite "
                << rec.drops.non_finite << ", status " << rec.drops.bad_status << ", malformed "
                << rec.drops.malformed << ", time " << rec.drops.time_order << "), gaps "
                << imp.imu.gaps.size() << ", L " << imp.alignment.offset << " s\n";
      EXPECT_EQ(rec.samples.size() + rec.drops.Total(), static_cast<std::size_t>(rec.rows_read));
      EXPECT_GE(rec.drops.dummy_zero, 1) << "README: row 0 is a dummy";
      for (const ImuSample& s : imp.imu.samples)
        ASSERT_TRUE(s.gyro.allFinite() && s.accel.allFinite()) << trial << " " << name;
      EXPECT_TRUE(std::isfinite(imp.alignment.offset));
      const bool body = std::string(name) == "CAR";
      EXPECT_EQ(imp.kind, body ? ImuKind::kBody : ImuKind::kWheel) << trial << " " << name;
    }
  }
  // README: trial02 IMU2_radial holds one NaN/inf row.
  const WidImuImport r = ImportWidImu(WidDir() + "/trial02", "IMU2_radial");
  EXPECT_EQ(r.recording.drops.non_finite, 1);
}

TEST(WidRecordings, RadialLeverArmIsItsDistanceFromTheHub) {
  SKIP_WITHOUT_WID();
  // Radial IMUs read about 40 m/s^2 of centripetal acceleration: their lever
  // arm is a decimetre or more; hub IMUs close to zero.
  constexpr double kMinRadialLever = 0.08, kMaxHubLever = 0.03;
  for (int k = 1; k <= 4; ++k) {
    const std::string dir = WidDir() + "/trial02";
    const WidImuImport radial = ImportWidImu(dir, "IMU" + std::to_string(k) + "_radial");
    const WidImuImport hub = ImportWidImu(dir, "IMU" + std::to_string(k));
    std::cout << "IMU" << k << ": radial |l| = " << radial.lever_arm.lever_arm_b.norm()
              << " m, hub |l| = " << hub.lever_arm.lever_arm_b.norm() << " m\n";
    EXPECT_GT(radial.lever_arm.lever_arm_b.norm(), kMinRadialLever);
    EXPECT_LT(hub.lever_arm.lever_arm_b.norm(), kMaxHubLever);
    // Consistency with the measured acceleration: omega^2 |l| against the
    // in-plane specific force while rolling fast.
    EXPECT_TRUE(radial.lever_arm.valid);
  }
}

}  // namespace
}  // namespace importers
}  // namespace wheelins
