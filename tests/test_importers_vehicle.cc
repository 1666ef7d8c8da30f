// Several WID hubs imported as one vehicle (importers/wid_vehicle.h, issue
// 20): on a synthetic two-rear-hub trial with known track width and clocks,
// the hubs' offsets, the track width and the sides are recovered, each hub's
// folder is the single import byte for byte, vehicle.yaml reads back
// (wheelins/core/vehicle_config.h), and every error is named. On the real
// trial02 (skipped without the recordings) the same round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/synthetic_wid_trial.h"
#include "support/test_temp_path.h"
#include "support/wid_dir.h"
#include "wheelins/core/error.h"
#include "wheelins/core/vehicle_config.h"
#include "wheelins/importers/wid_dataset.h"
#include "wheelins/importers/wid_vehicle.h"

namespace wheelins {
namespace importers {
namespace {

namespace fs = std::filesystem;
using test_support::SyntheticTrialOptions;
using test_support::WriteSyntheticTrial;

constexpr double kTrack = 1.5;           // [m] true track width of the synthetic car
constexpr double kTrackTolerance = 0.05; // [m]
constexpr double kRightStart = 1.0;      // [s] reference time of IMU2's first row
constexpr double kLeftStart = 2.5;       // [s] IMU4's
constexpr double kOffsetTolerance = 0.05;  // [s] against GNSS (as test_importers_trial)
constexpr double kHubTolerance = 0.02;   // [s] hub to hub
constexpr double kTurns = 1.0;           // [rad] heading wave amplitude: turns to fit T on

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

class VehicleImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = wheelins::test::TestTempPath("trial");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A rear hub: right (IMU2, axle right, y = +T/2) or left (IMU4, axle
  // left, y = -T/2); both written against the same route (GNSS.csv).
  // Rows of [gap_begin, gap_begin + gap_length) of the sensor clock removed.
  void WriteHub(const std::string& name, bool right, double imu_start, double gap_begin = -1.0,
                double gap_length = 0.0, double drive = SyntheticTrialOptions().drive) {
    SyntheticTrialOptions o;
    o.drive = drive;
    o.seed = right ? 1 : 2;
    o.axle = right ? AxleDirection::kRight : AxleDirection::kLeft;
    o.lateral_offset = (right ? 0.5 : -0.5) * kTrack;
    o.imu_start = imu_start;
    o.heading_amplitude = kTurns;
    o.gap_begin = gap_begin;
    o.gap_length = gap_length;
    WriteSyntheticTrial(dir_, name, o);
  }
  std::string ErrorOf(const WidVehicleOptions& vo) {
    try {
      ImportWidVehicle(dir_, vo);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

TEST_F(VehicleImportTest, RecoversOffsetsTrackWidthAndWritesAVehicle) {
  WriteHub("IMU2", true, kRightStart);
  WriteHub("IMU4", false, kLeftStart);
  WidVehicleOptions vo;
  vo.imus = {"IMU2", "IMU4"};
  const WidVehicleImport v = ImportWidVehicle(dir_, vo);
  std::cout << VehicleSummary(v);
  ASSERT_EQ(v.imus.size(), 2u);
  EXPECT_EQ(v.wheels[0], VehicleWheel::kRearRight);
  EXPECT_EQ(v.wheels[1], VehicleWheel::kRearLeft);
  // t_ref = t_sensor - L with the first row at t_ref = imu_start: L = -imu_start.
  EXPECT_NEAR(v.imus[0].alignment.offset, -kRightStart, kOffsetTolerance);
  EXPECT_NEAR(v.imus[1].alignment.offset, -kLeftStart, kOffsetTolerance);
  ASSERT_EQ(v.offsets.size(), 1u);
  EXPECT_NEAR(v.offsets[0].hubs.offset, 0.0, kHubTolerance);
  EXPECT_NEAR(v.time_offset[1], -v.offsets[0].hubs.offset, 1e-12);
  ASSERT_TRUE(v.track_width.valid);
  EXPECT_NEAR(v.track_width.value, kTrack, kTrackTolerance);
  ASSERT_TRUE(v.geometry.track_width.has_value());
  EXPECT_FALSE(v.geometry.wheelbase.has_value());
  EXPECT_FALSE(v.track_width_given);

  const std::string out = wheelins::test::TestTempPath("vehicle");
  fs::remove_all(out);
  WidDatasetOptions o;
  o.trial_label = "synthetic";
  const WidVehicleFiles files = WriteWidVehicleDataset(v, o, out);
  // Each hub's folder is what the single import writes.
  const std::string single = wheelins::test::TestTempPath("single");
  WidDatasetOptions so = o;
  so.trial_label = "synthetic IMU4";
  const WidDatasetFiles one = WriteWidDataset(ImportWidImu(dir_, "IMU4"), so, single);
  EXPECT_EQ(ReadAll(one.config), ReadAll(files.imus[1].config));
  EXPECT_EQ(ReadAll(one.imu), ReadAll(files.imus[1].imu));
  EXPECT_EQ(ReadAll(one.truth), ReadAll(files.imus[1].truth));

  const VehicleRunConfig vc = LoadVehicleRunConfig(files.config, {"gnss"});
  ASSERT_EQ(vc.imus.size(), 2u);
  EXPECT_EQ(vc.imus[0].name, "IMU2");
  EXPECT_EQ(vc.imus[1].wheel, VehicleWheel::kRearLeft);
  EXPECT_NEAR(vc.imus[1].time_offset, v.time_offset[1], 1e-6);
  EXPECT_NEAR(vc.imus[1].p_v_wheel.y(), -0.5 * *v.geometry.track_width, 1e-9);
  EXPECT_EQ(fs::path(vc.shared.truth_path).filename(), "vehicle_truth.txt");
  EXPECT_TRUE(fs::exists(vc.shared.truth_path));
  EXPECT_GT(vc.overlap_end, vc.overlap_begin);
  fs::remove_all(out);
  fs::remove_all(single);
}

TEST_F(VehicleImportTest, ErrorsAreNamed) {
  WriteHub("IMU2", true, kRightStart);
  WriteHub("IMU4", false, kLeftStart);
  WidVehicleOptions same;
  same.imus = {"IMU2", "IMU4"};
  same.wheels = {VehicleWheel::kRearLeft, VehicleWheel::kRearLeft};
  EXPECT_NE(ErrorOf(same).find("IMU2 and IMU4 are both given as rear_left"), std::string::npos)
      << ErrorOf(same);

  WidVehicleOptions twice;
  twice.imus = {"IMU2", "IMU2"};
  EXPECT_NE(ErrorOf(twice).find("IMU2 given twice"), std::string::npos) << ErrorOf(twice);

  WidVehicleOptions swapped;
  swapped.imus = {"IMU2", "IMU4"};
  swapped.wheels = {VehicleWheel::kRearLeft, VehicleWheel::kRearRight};
  const std::string side = ErrorOf(swapped);
  EXPECT_NE(side.find("IMU2.csv"), std::string::npos) << side;
  EXPECT_NE(side.find("given as rear_left but its measured axle points right"), std::string::npos) << side;

  // Without the outward-facing rule the yaw rate still tells the sides.
  swapped.hubs_face_outward = false;
  const std::string yaw = ErrorOf(swapped);
  EXPECT_NE(yaw.find("sides contradict the reference's yaw rate"), std::string::npos) << yaw;
  EXPECT_NE(yaw.find("IMU2, given as rear_left, is the slower wheel in left turns"), std::string::npos) << yaw;
}

TEST_F(VehicleImportTest, HubsThatDoNotOverlapAreNamed) {
  // A long drive: IMU2's rows end at 70 s of its clock (71 s reference),
  // IMU4's begin at 74 s of its (75 s reference; its dummy first row keeps
  // the clock origin); each is long enough to align with GNSS.csv.
  constexpr double kDrive = 150.0, kForever = 1e6;
  WriteHub("IMU2", true, kRightStart, 70.0, kForever, kDrive);
  WriteHub("IMU4", false, kRightStart, 0.0, 74.0, kDrive);
  WidVehicleOptions vo;
  vo.imus = {"IMU2", "IMU4"};
  vo.track_width = kTrack;
  const std::string message = ErrorOf(vo);
  EXPECT_NE(message.find("IMU4.csv: does not overlap in time with IMU2"), std::string::npos) << message;
}

TEST_F(VehicleImportTest, ATrackWidthThatCannotBeEstimatedIsAskedFor) {
  WriteHub("IMU2", true, kRightStart);
  WriteHub("IMU1", true, kRightStart);  // front right: no axle pair
  WidVehicleOptions vo;
  vo.imus = {"IMU2", "IMU1"};
  const std::string message = ErrorOf(vo);
  EXPECT_NE(message.find("--track_width: needed for IMU2 (rear_right): no two hubs of one axle"),
            std::string::npos)
      << message;
}

TEST(VehicleImportWid, Trial02RearHubsAndCar) {
  SKIP_WITHOUT_WID();
  const std::string trial = test_support::WidDir() + "/trial02";
  WidVehicleOptions vo;
  vo.imus = {"IMU2", "IMU4", "CAR"};
  const WidVehicleImport v = ImportWidVehicle(trial, vo);
  std::cout << VehicleSummary(v);
  // A small car's track width (WID does not document it).
  constexpr double kMinTrack = 1.3, kMaxTrack = 1.6;
  ASSERT_TRUE(v.track_width.valid);
  EXPECT_GT(v.track_width.value, kMinTrack);
  EXPECT_LT(v.track_width.value, kMaxTrack);
  ASSERT_EQ(v.offsets.size(), 1u);
  EXPECT_LT(std::abs(v.offsets[0].hubs.offset), kOffsetTolerance);
  ASSERT_TRUE(v.odometer.has_value());
  const std::string out = wheelins::test::TestTempPath("wid02");
  fs::remove_all(out);
  WidDatasetOptions o;
  o.trial_label = trial;
  const WidVehicleFiles files = WriteWidVehicleDataset(v, o, out);
  const VehicleRunConfig vc = LoadVehicleRunConfig(files.config, {"gnss"});
  ASSERT_EQ(vc.imus.size(), 3u);
  EXPECT_EQ(vc.imus[2].wheel, VehicleWheel::kBody);
  EXPECT_FALSE(vc.imus[2].run.odometer_path.empty());
  // The single import of the same hub writes the same folder.
  WidDatasetOptions so = o;
  so.trial_label = trial + " IMU2";
  const std::string single = wheelins::test::TestTempPath("wid02_single");
  const WidDatasetFiles one = WriteWidDataset(ImportWidImu(trial, "IMU2"), so, single);
  EXPECT_EQ(ReadAll(one.config), ReadAll(files.imus[0].config));
  EXPECT_EQ(ReadAll(one.imu), ReadAll(files.imus[0].imu));
  fs::remove_all(out);
  fs::remove_all(single);
}

}  // namespace
}  // namespace importers
}  // namespace wheelins
