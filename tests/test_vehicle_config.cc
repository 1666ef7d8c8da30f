// The several-IMU run config (wheelins/core/vehicle_config.h, issue 20): a
// vehicle.yaml written by FormatVehicleConfig reads back to what was written
// (wheel centres from the geometry, shared sections, time offsets), and every
// check names the file, the line and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/test_temp_path.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/vehicle_config.h"

namespace wheelins {
namespace {

namespace fs = std::filesystem;

constexpr double kTrack = 1.6;
constexpr double kWheelbase = 2.8;
constexpr double kRate = 100.0;  // [Hz] of the little IMU files
constexpr int kSamples = 200;

// A folder with IMU files and single-IMU configs for the entries below.
class VehicleConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::TestTempPath("vehicle");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // An IMU file of kSamples at kRate from t0 (binary or text).
  std::string WriteImu(const std::string& name, double t0, bool binary) {
    ImuSeries s;
    for (int k = 0; k < kSamples; ++k) {
      ImuSample x;
      x.t = t0 + k / kRate;
      x.accel = Vec3(0.0, 0.0, -9.8);
      s.push_back(x);
    }
    const std::string path = dir_ + "/" + name + (binary ? ".bin" : ".txt");
    if (binary) WriteWheelInsImuBinary(path, s);
    else WriteImuText(path, s);
    return path;
  }
  // A single-IMU config: installation with `axle` (or a body section).
  std::string WriteConfig(const std::string& name, const std::string& axle, double t0 = 0.0,
                          double imu_time_offset = 0.0, bool binary = true) {
    const std::string imu = WriteImu(name, t0, binary);
    std::ofstream f(dir_ + "/" + name + ".yaml");
    f << "imu:\n  path: " << imu << "\n  time_offset: " << imu_time_offset << "\n"
      << "imu_noise: {arw: 0.1, vrw: 0.1, gb_std: 10, ab_std: 100, gs_std: 100, as_std: 100}\n";
    if (axle == "body")
      f << "body:\n  rpy_v_b: [0, 0, 0]\n  lever_arm: [0.5, 0.2, 0.1]\n";
    else
      f << "installation:\n  wheel_radius: 0.3\n  axle_direction: " << axle << "\n";
    return name + ".yaml";
  }
  std::string WriteVehicle(const std::string& text) {
    const std::string path = dir_ + "/vehicle.yaml";
    std::ofstream(path) << text;
    return path;
  }
  // Loads `text` and returns the InputError message (empty if none).
  std::string ErrorOf(const std::string& text) {
    try {
      LoadVehicleRunConfig(WriteVehicle(text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string TwoRear(const std::string& vehicle = "vehicle: {track_width: 1.6}\n") {
    return vehicle + "imus:\n  - name: l\n    wheel: rear_left\n    config: " +
           WriteConfig("l", "left") + "\n  - name: r\n    wheel: rear_right\n    config: " +
           WriteConfig("r", "right") + "\n";
  }
  std::string dir_;
};

TEST_F(VehicleConfigTest, RoundTrip) {
  VehicleConfigText t;
  t.header_comment = "test vehicle\nsecond line";
  t.geometry.track_width = kTrack;
  t.geometry.wheelbase = kWheelbase;
  t.imus = {{"rl", VehicleWheel::kRearLeft, WriteConfig("rl", "left"), 0.0, std::nullopt, "x"},
            {"rr", VehicleWheel::kRearRight, WriteConfig("rr", "right", 0.5), -0.25, std::nullopt, ""},
            {"fl", VehicleWheel::kFrontLeft, WriteConfig("fl", "left", 0.0, 0.0, false), 0.0,
             Vec3(2.7, -0.7, 0.1), ""},
            {"car", VehicleWheel::kBody, WriteConfig("car", "body"), 0.0, std::nullopt, ""}};
  t.truth_path = "vehicle_truth.txt";
  t.extra_sections = "mechanization:\n  latitude: 30\nupdates:\n  interval: 0.25\n";
  const std::string path = WriteVehicle(FormatVehicleConfig(t));
  ASSERT_TRUE(IsVehicleConfig(path));
  EXPECT_FALSE(IsVehicleConfig(dir_ + "/rl.yaml"));

  const VehicleRunConfig v = LoadVehicleRunConfig(path);
  ASSERT_EQ(v.imus.size(), t.imus.size());
  EXPECT_DOUBLE_EQ(*v.geometry.track_width, kTrack);
  EXPECT_DOUBLE_EQ(*v.geometry.wheelbase, kWheelbase);
  for (std::size_t i = 0; i < t.imus.size(); ++i) {
    EXPECT_EQ(v.imus[i].name, t.imus[i].name);
    EXPECT_EQ(v.imus[i].wheel, t.imus[i].wheel);
    EXPECT_EQ(v.imus[i].config_path, fs::path(dir_ + "/" + t.imus[i].config).lexically_normal());
    EXPECT_DOUBLE_EQ(v.imus[i].time_offset, t.imus[i].time_offset);
    EXPECT_EQ(v.imus[i].position_given, t.imus[i].position.has_value());
  }
  EXPECT_TRUE(v.imus[0].p_v_wheel.isApprox(Vec3(0.0, -kTrack / 2.0, 0.0)));
  EXPECT_TRUE(v.imus[1].p_v_wheel.isApprox(Vec3(0.0, kTrack / 2.0, 0.0)));
  EXPECT_TRUE(v.imus[2].p_v_wheel.isApprox(*t.imus[2].position));
  // Body: the IMU centre, -C_v_b l_b with C_v_b = I.
  EXPECT_TRUE(v.imus[3].p_v_wheel.isApprox(Vec3(-0.5, -0.2, -0.1)));
  EXPECT_EQ(v.imus[0].run.installation.axle, AxleDirection::kLeft);
  EXPECT_EQ(v.shared.truth_path, fs::path(dir_ + "/vehicle_truth.txt").lexically_normal());
  EXPECT_NEAR(v.shared.mechanization.latitude, 30.0 * kDegToRad, 1e-12);
  EXPECT_DOUBLE_EQ(v.shared.update_interval, 0.25);
  // rr starts 0.5 s late and its time_offset moves it 0.25 s earlier.
  EXPECT_DOUBLE_EQ(v.imus[1].first_time, 0.25);
  EXPECT_DOUBLE_EQ(v.overlap_begin, 0.25);
  EXPECT_NEAR(v.overlap_end, (kSamples - 1) / kRate, 1e-12);
  const RunConfig run = VehicleImuRun(v, 1);
  EXPECT_DOUBLE_EQ(run.imu.time_offset, -0.25);
  EXPECT_DOUBLE_EQ(run.update_interval, 0.25);
  EXPECT_DOUBLE_EQ(v.imus[1].run.update_interval, RunConfig().update_interval);
}

TEST_F(VehicleConfigTest, ReadsADocumentedExample) {
  const VehicleRunConfig v = LoadVehicleRunConfig(WriteVehicle(TwoRear()));
  EXPECT_EQ(v.imus[0].name, "l");
  EXPECT_FALSE(v.geometry.wheelbase.has_value());
  EXPECT_TRUE(v.shared.truth_path.empty());
}

struct BadCase {
  const char* what;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message
};

TEST_F(VehicleConfigTest, EveryErrorNamesFileLineAndKey) {
  const std::string l = WriteConfig("l", "left");
  const std::string r = WriteConfig("r", "right");
  const std::string r2 = WriteConfig("r2", "right");
  const std::string fl = WriteConfig("fl", "left");
  const std::string car = WriteConfig("car", "body");
  const std::string late = WriteConfig("late", "right", 100.0);
  const std::string entry_l = "  - name: l\n    wheel: rear_left\n    config: " + l + "\n";
  const std::vector<BadCase> cases = {
      {"unknown wheel", "imus:\n  - name: l\n    wheel: middle\n    config: " + l + "\n",
       {"line 3", "key imus[0].wheel", "expected one of"}},
      {"duplicate name", "vehicle: {track_width: 1.6}\nimus:\n" + entry_l +
                             "  - name: l\n    wheel: rear_right\n    config: " + r + "\n",
       {"line 6", "key imus[1].name", "duplicate name 'l'"}},
      {"duplicate wheel", "imus:\n" + entry_l + "  - name: x\n    wheel: rear_left\n    config: " + fl + "\n",
       {"line 6", "key imus[1].wheel", "duplicate wheel 'rear_left'"}},
      {"track width missing on a shared axle",
       "vehicle: {wheelbase: 2}\nimus:\n" + entry_l + "  - name: r\n    wheel: rear_right\n    config: " + r + "\n",
       {"line 1", "key vehicle.track_width", "rear_left and rear_right share an axle"}},
      {"wheelbase missing with a front wheel",
       "vehicle:\n  track_width: 1.6\nimus:\n  - name: f\n    wheel: front_left\n    config: " + fl + "\n",
       {"line 2", "key vehicle.wheelbase", "front wheel front_left"}},
      {"body entry without body:", "imus:\n  - name: b\n    wheel: body\n    config: " + l + "\n",
       {"line 4", "key imus[0].config", "no body: section"}},
      {"wheel entry without installation:",
       "imus:\n  - name: w\n    wheel: rear_left\n    config: " + car + "\n    position: [0, 0, 0]\n",
       {"line 4", "key imus[0].config", "no installation: section"}},
      {"config missing", "imus:\n  - name: w\n    wheel: body\n    config: nowhere.yaml\n",
       {"line 4", "key imus[0].config", "does not exist"}},
      {"no overlap", "vehicle: {track_width: 1.6}\nimus:\n" + entry_l +
                         "  - name: late\n    wheel: rear_right\n    config: " + late + "\n",
       {"line 6", "key imus[1].time_offset", "do not overlap in time"}},
      {"axles of one axle both right", "vehicle: {track_width: 1.6}\nimus:\n  - name: a\n    wheel: rear_left\n"
                                       "    config: " + r2 + "\n  - name: r\n    wheel: rear_right\n    config: " + r + "\n",
       {"line 7", "key imus[1].wheel", "both IMUs' axles point right"}},
      {"bad name", "imus:\n  - name: a-b\n    wheel: body\n    config: " + car + "\n",
       {"line 2", "key imus[0].name", "[A-Za-z0-9_]+"}},
      {"unknown key in an entry", "imus:\n  - name: b\n    wheel: body\n    config: " + car + "\n    offset: 1\n",
       {"line 5", "key imus[0].offset", "unknown key"}},
      {"no imus", "vehicle: {track_width: 1.6}\nimus: []\n", {"line 2", "key imus", "1 to 5 entries"}},
      {"config key missing", "imus:\n  - name: b\n    wheel: body\n", {"line 2", "key imus[0].config", "missing"}},
      {"track width missing, no vehicle section",
       "imus:\n  - name: r\n    wheel: rear_right\n    config: " + r + "\n",
       {"key vehicle.track_width", "rear_right (imus[0].wheel) has no position:"}},
  };
  for (const BadCase& c : cases) {
    const std::string message = ErrorOf(c.text);
    ASSERT_FALSE(message.empty()) << c.what << " was accepted";
    EXPECT_NE(message.find("vehicle.yaml"), std::string::npos) << c.what << ": " << message;
    for (const std::string& s : c.expected)
      EXPECT_NE(message.find(s), std::string::npos) << c.what << ": '" << s << "' not in: " << message;
  }
}

TEST_F(VehicleConfigTest, MirroredHubsCheckCanBeTurnedOff) {
  const std::string text = "vehicle: {track_width: 1.6, mirrored_hubs: false}\nimus:\n  - name: a\n"
                           "    wheel: rear_left\n    config: " + WriteConfig("a", "right") +
                           "\n  - name: r\n    wheel: rear_right\n    config: " + WriteConfig("r", "right") + "\n";
  EXPECT_EQ(LoadVehicleRunConfig(WriteVehicle(text)).imus.size(), 2u);
}

}  // namespace
}  // namespace wheelins
