// Tests of ConfigReader and LoadRunConfig (wheelins/core/config.h): the
// native and the original Wheel-INS layouts, unit conversion, installation
// forms, and every configuration error naming the file and the key path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "wheelins/core/config.h"
#include "wheelins/core/error.h"

namespace wheelins {
namespace {

const std::string kDataDir = std::string(WHEELINS_TEST_DATA_DIR) + "/core_io";
// Independent unit definitions (not the constants under test).
constexpr double kPiLiteral = 3.141592653589793;
constexpr double kDeg = kPiLiteral / 180.0;
constexpr double kTol = 1e-12;

// A YAML file in a fresh temporary folder.
class TempYaml {
 public:
  explicit TempYaml(const std::string& text, const std::string& name = "run.yaml") {
    dir_ = std::filesystem::temp_directory_path() /
           ("wheelins_test_config_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / name).string();
    std::ofstream(path_) << text;
  }
  ~TempYaml() { std::filesystem::remove_all(dir_); }
  const std::string& path() const { return path_; }
  std::string dir() const { return dir_.string(); }

 private:
  static int counter_;
  std::filesystem::path dir_;
  std::string path_;
};
int TempYaml::counter_ = 0;

// A minimal valid native configuration, with `extra` appended.
std::string Native(const std::string& extra = "", const std::string& noise_extra = "") {
  return "imu:\n  path: imu.bin\n"
         "installation:\n  wheel_radius: 0.3\n"
         "imu_noise:\n  arw: 1\n  vrw: 1\n  gb_std: 1\n  ab_std: 1\n  gs_std: 1\n  as_std: 1\n" +
         noise_extra + extra;
}

// Runs LoadRunConfig on `text` and returns the InputError message; fails if
// none is thrown.
std::string LoadError(const std::string& text, const std::vector<std::string>& modules = {}) {
  TempYaml f(text);
  try {
    LoadRunConfig(f.path(), modules);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f.path());
    const std::string msg = e.what();
    EXPECT_NE(msg.find(f.path()), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(ConfigOriginal, ReadsTheOriginalWheelInsConfigAsItIs) {
  const std::string path = kDataDir + "/wheelins_original_robot.yaml";
  const RunConfig c = LoadRunConfig(path);
  EXPECT_TRUE(c.original_layout);
  EXPECT_EQ(c.config_path, path);
  EXPECT_EQ(c.imu.path, std::filesystem::path(kDataDir + "/imu_small.bin").lexically_normal().string());
  EXPECT_EQ(c.imu.format, "wheelins_bin");
  const char* home = std::getenv("HOME");
  ASSERT_NE(home, nullptr);
  EXPECT_EQ(c.output_dir, std::string(home) + "/wheelins_test_output/robot");
  EXPECT_DOUBLE_EQ(c.imu.rate, 200.0);
  EXPECT_DOUBLE_EQ(c.imu.start_time, 132030.0);
  EXPECT_LT(c.imu.end_time, 0.0);
  EXPECT_TRUE(c.initial.position_std.isApprox(Vec3(0.05, 0.05, 0.05)));
  EXPECT_TRUE(c.initial.velocity_std.isApprox(Vec3(0.05, 0.05, 0.05)));
  EXPECT_NEAR(c.initial.attitude_std.x(), 1.0 * kDeg, kTol);
  EXPECT_NEAR(c.initial.attitude_std.z(), 0.1 * kDeg, kTol);
  // imunoise units: deg/sqrt(h), m/s/sqrt(h), deg/h, mGal, ppm, h.
  EXPECT_NEAR(c.imu_noise.arw, 1.2 * kDeg / 60.0, kTol);
  EXPECT_NEAR(c.imu_noise.vrw, 6.0 / 60.0, kTol);
  EXPECT_NEAR(c.imu_noise.gb_std, 50.0 * kDeg / 3600.0, kTol);
  EXPECT_NEAR(c.imu_noise.ab_std, 2000.0 * 1e-5, kTol);
  EXPECT_NEAR(c.imu_noise.gs_std, 50e-6, kTol);
  EXPECT_NEAR(c.imu_noise.as_std, 500e-6, kTol);
  EXPECT_NEAR(c.imu_noise.corr_time, 3600.0, kTol);
  // MisalignAngle [roll, pitch, heading]: roll ignored.
  const WheelInstallation& w = c.installation;
  EXPECT_NEAR(w.mount_pitch, -3.38 * kDeg, kTol);
  EXPECT_NEAR(w.mount_heading, 1.25 * kDeg, kTol);
  EXPECT_TRUE(w.C_w0_b.isApprox(Mat3::Identity()));
  EXPECT_EQ(w.axle, AxleDirection::kRight);
  EXPECT_TRUE(w.lever_arm_b.isApprox(Vec3(-0.015, 0.005, 0.005)));
  EXPECT_DOUBLE_EQ(w.wheel_radius, 0.097);
  EXPECT_TRUE(c.wheel_speed_std.isApprox(Vec3(0.035, 0.02, 0.02)));
  EXPECT_DOUBLE_EQ(c.update_interval, 0.5);
  EXPECT_FALSE(c.wheel_speed_gyro_compensation);
  // Original layout (axle right, IMU x along it): rolling forward spins the
  // IMU about -x, v = -r * gyro_x (ignoring the small mounting angles).
  WheelInstallation level = w;
  level.mount_pitch = level.mount_heading = 0.0;
  EXPECT_NEAR(level.WheelSpeed(Vec3(-10.0, 0.0, 0.0)), 0.97, kTol);
}

TEST(ConfigOriginal, MistypedOriginalKeyNamesTheKey) {
  const std::string good = kDataDir + "/wheelins_original_robot.yaml";
  std::ifstream in(good);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string bad = text.substr(0, text.find("Wheel_Radius")) + "Wheel_radius: 0.097\n" +
                          "ifCompVel: false\n";
  const std::string msg = LoadError(bad);
  EXPECT_TRUE(Contains(msg, "Wheel_Radius") || Contains(msg, "Wheel_radius")) << msg;
}

TEST(ConfigOriginal, OtherImuDataLenIsOutOfRange) {
  std::ifstream in(kDataDir + "/wheelins_original_robot.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string bad = text.replace(text.find("imudatalen: 7"), 13, "imudatalen: 8");
  const std::string msg = LoadError(bad);
  EXPECT_TRUE(Contains(msg, "key imudatalen")) << msg;
  EXPECT_TRUE(Contains(msg, "out of range")) << msg;
}

TEST(ConfigNative, ReadsEverySection) {
  const std::string path = kDataDir + "/native_full.yaml";
  const RunConfig c = LoadRunConfig(path, {"ekf"});
  EXPECT_FALSE(c.original_layout);
  EXPECT_EQ(c.imu.path, kDataDir + "/imu_small.txt");
  EXPECT_EQ(c.imu.format, "text");
  EXPECT_DOUBLE_EQ(c.imu.rate, 200.0);
  EXPECT_DOUBLE_EQ(c.imu.time_offset, 0.25);
  EXPECT_DOUBLE_EQ(c.imu.max_gap, 0.2);
  EXPECT_FALSE(c.imu.increments);
  EXPECT_TRUE(c.imu.drop_non_finite);
  EXPECT_EQ(c.truth_path, kDataDir + "/truth.txt");
  EXPECT_EQ(c.odometer_path, kDataDir + "/odo.bin");
  EXPECT_EQ(c.output_dir, std::string(std::getenv("HOME")) + "/wheelins_out");
  const WheelInstallation& w = c.installation;
  EXPECT_EQ(w.axle, AxleDirection::kLeft);
  EXPECT_NEAR(w.mount_pitch, 2.5 * kDeg, kTol);
  EXPECT_NEAR(w.mount_heading, -4.5 * kDeg, kTol);
  EXPECT_TRUE(w.lever_arm_b.isApprox(Vec3(0.01, -0.02, 0.03)));
  EXPECT_DOUBLE_EQ(w.wheel_radius, 0.29);
  // axle_axis "+z": the IMU z axis lies along the wheel x axis (the axle).
  EXPECT_TRUE((w.C_w0_b * Vec3::UnitZ()).isApprox(Vec3::UnitX()));
  EXPECT_NEAR(c.imu_noise.arw, 0.6 * kDeg / 60.0, kTol);
  EXPECT_NEAR(c.imu_noise.vrw, 3.0 / 60.0, kTol);
  EXPECT_NEAR(c.imu_noise.gb_std, 36.0 * kDeg / 3600.0, kTol);
  EXPECT_NEAR(c.imu_noise.ab_std, 1000e-5, kTol);
  EXPECT_NEAR(c.imu_noise.gs_std, 100e-6, kTol);
  EXPECT_NEAR(c.imu_noise.as_std, 200e-6, kTol);
  EXPECT_NEAR(c.imu_noise.corr_time, 7200.0, kTol);
  EXPECT_TRUE(c.initial.position_n.isApprox(Vec3(1, 2, 3)));
  EXPECT_TRUE(c.initial.attitude_std.isApprox(Vec3(1, 2, 3) * kDeg));
  ASSERT_TRUE(c.initial.attitude_rpy.has_value());
  EXPECT_TRUE(c.initial.attitude_rpy->isApprox(Vec3(10, 20, 30) * kDeg));
  ASSERT_TRUE(c.initial.vehicle_heading.has_value());
  EXPECT_NEAR(*c.initial.vehicle_heading, 45 * kDeg, kTol);
  EXPECT_DOUBLE_EQ(c.initial.static_duration, 5.0);
  EXPECT_DOUBLE_EQ(c.mechanization.gravity, 9.8);
  EXPECT_TRUE(c.mechanization.earth_rotation);
  EXPECT_NEAR(c.mechanization.latitude, 30 * kDeg, kTol);
  EXPECT_TRUE(c.wheel_speed_std.isApprox(Vec3(0.05, 0.03, 0.04)));
  EXPECT_DOUBLE_EQ(c.update_interval, 0.25);
  EXPECT_DOUBLE_EQ(c.speed_window, 0.2);
  EXPECT_FALSE(c.wheel_speed_gyro_compensation);
}

TEST(ConfigNative, DefaultsOfOptionalKeys) {
  TempYaml f(Native());
  const RunConfig c = LoadRunConfig(f.path());
  EXPECT_EQ(c.imu.path, f.dir() + "/imu.bin");
  EXPECT_EQ(c.imu.format, "auto");
  EXPECT_DOUBLE_EQ(c.imu.start_time, 0.0);
  EXPECT_LT(c.imu.end_time, 0.0);
  EXPECT_DOUBLE_EQ(c.imu.max_gap, 0.1);
  EXPECT_FALSE(c.imu.drop_non_finite);
  EXPECT_TRUE(c.installation.C_w0_b.isApprox(Mat3::Identity()));
  EXPECT_EQ(c.installation.axle, AxleDirection::kRight);
  EXPECT_DOUBLE_EQ(c.imu_noise.corr_time, 3600.0);
  EXPECT_DOUBLE_EQ(c.mechanization.gravity, kDefaultGravity);
  EXPECT_FALSE(c.mechanization.earth_rotation);
  EXPECT_TRUE(c.truth_path.empty());
}

// Every signed axis word gives a proper rotation with that IMU axis along
// the wheel x axis, completed cyclically (docs/config.md).
TEST(ConfigNative, AxleAxisWordsGiveRightHandedRotations) {
  const char* kWords[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  for (int k = 0; k < 6; ++k) {
    const std::string text =
        "imu:\n  path: imu.bin\ninstallation:\n  wheel_radius: 0.3\n  axle_axis: \"" +
        std::string(kWords[k]) +
        "\"\nimu_noise:\n  arw: 1\n  vrw: 1\n  gb_std: 1\n  ab_std: 1\n  gs_std: 1\n  as_std: 1\n";
    TempYaml g(text);
    const Mat3 C = LoadRunConfig(g.path()).installation.C_w0_b;
    const double sign = kWords[k][0] == '+' ? 1.0 : -1.0;
    const int axis = kWords[k][1] - 'x';
    EXPECT_TRUE((C * (sign * Vec3::Unit(axis))).isApprox(Vec3::UnitX())) << kWords[k];
    EXPECT_TRUE((C.transpose() * C).isApprox(Mat3::Identity())) << kWords[k];
    EXPECT_NEAR(C.determinant(), 1.0, kTol) << kWords[k];
    // Cyclic completion: w0's y axis is the next IMU axis.
    EXPECT_TRUE((C * Vec3::Unit((axis + 1) % 3)).isApprox(Vec3::UnitY())) << kWords[k];
  }
}

TEST(ConfigNative, NominalRotationAsMatrixOrEuler) {
  {
    const std::string text = "imu:\n  path: imu.bin\ninstallation:\n  wheel_radius: 0.3\n"
                             "  C_w0_b: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]\n"
                             "imu_noise:\n  arw: 1\n  vrw: 1\n  gb_std: 1\n  ab_std: 1\n"
                             "  gs_std: 1\n  as_std: 1\n";
    TempYaml g(text);
    const Mat3 C = LoadRunConfig(g.path()).installation.C_w0_b;
    EXPECT_TRUE((C * Vec3::UnitZ()).isApprox(Vec3::UnitX()));
  }
  {
    const std::string text = "imu:\n  path: imu.bin\ninstallation:\n  wheel_radius: 0.3\n"
                             "  rpy_w0_b: [0, 0, 90]\n"
                             "imu_noise:\n  arw: 1\n  vrw: 1\n  gb_std: 1\n  ab_std: 1\n"
                             "  gs_std: 1\n  as_std: 1\n";
    TempYaml g(text);
    const Mat3 C = LoadRunConfig(g.path()).installation.C_w0_b;
    // Rz(90 deg): the IMU x axis maps to w0's y axis.
    EXPECT_TRUE((C * Vec3::UnitX()).isApprox(Vec3::UnitY()));
  }
}

TEST(ConfigErrors, MissingFile) {
  const std::string path = "/nonexistent/folder/run.yaml";
  try {
    LoadRunConfig(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(e.what(), path)) << e.what();
    EXPECT_TRUE(Contains(e.what(), "not found")) << e.what();
  }
}

TEST(ConfigErrors, YamlSyntaxErrorNamesTheLine) {
  const std::string msg = LoadError("imu:\n  path: imu.bin\n  rate: [1, 2\ninstallation: {\n");
  EXPECT_TRUE(Contains(msg, "line ")) << msg;
  EXPECT_TRUE(Contains(msg, "syntax")) << msg;
}

TEST(ConfigErrors, MissingRequiredKey) {
  const std::string msg = LoadError(
      "imu:\n  rate: 200\ninstallation:\n  wheel_radius: 0.3\n"
      "imu_noise:\n  arw: 1\n  vrw: 1\n  gb_std: 1\n  ab_std: 1\n  gs_std: 1\n  as_std: 1\n");
  EXPECT_TRUE(Contains(msg, "key imu.path")) << msg;
  EXPECT_TRUE(Contains(msg, "missing")) << msg;
}

TEST(ConfigErrors, MissingRequiredSection) {
  const std::string msg = LoadError("imu:\n  path: imu.bin\ninstallation:\n  wheel_radius: 0.3\n");
  EXPECT_TRUE(Contains(msg, "key imu_noise")) << msg;
}

TEST(ConfigErrors, WrongTypeNamesFileLineAndKey) {
  const std::string text = "imu:\n  path: imu.bin\ninstallation:\n  wheel_radius: 0.3\n"
                           "imu_noise:\n  arw: abc\n  vrw: 1\n  gb_std: 1\n  ab_std: 1\n"
                           "  gs_std: 1\n  as_std: 1\n";
  const std::string msg = LoadError(text);
  EXPECT_TRUE(Contains(msg, "key imu_noise.arw")) << msg;
  EXPECT_TRUE(Contains(msg, "line 6")) << msg;
  EXPECT_TRUE(Contains(msg, "'abc'")) << msg;
}

TEST(ConfigErrors, WrongTypeForListAndBool) {
  EXPECT_TRUE(Contains(LoadError(Native("initial:\n  position_std: 0.1\n")),
                       "key initial.position_std"));
  EXPECT_TRUE(Contains(LoadError(Native("initial:\n  position_std: [0.1, 0.1]\n")),
                       "key initial.position_std"));
  EXPECT_TRUE(Contains(LoadError(Native("mechanization:\n  earth_rotation: maybe\n")),
                       "key mechanization.earth_rotation"));
  EXPECT_TRUE(Contains(LoadError(Native("installation2:\n  x: 1\n")), "key installation2"));
}

TEST(ConfigErrors, OutOfRangeValue) {
  const std::string text = "imu:\n  path: imu.bin\ninstallation:\n  wheel_radius: -0.3\n"
                           "imu_noise:\n  arw: 1\n  vrw: 1\n  gb_std: 1\n  ab_std: 1\n"
                           "  gs_std: 1\n  as_std: 1\n";
  const std::string msg = LoadError(text);
  EXPECT_TRUE(Contains(msg, "key installation.wheel_radius")) << msg;
  EXPECT_TRUE(Contains(msg, "out of range")) << msg;
  const std::string neg_noise = LoadError(Native("", "  corr_time: -1\n"));
  EXPECT_TRUE(Contains(neg_noise, "key imu_noise.corr_time")) << neg_noise;
  const std::string choice = LoadError(Native().replace(
      Native().find("path: imu.bin"), 13, "path: imu.bin\n  non_finite: skip"));
  EXPECT_TRUE(Contains(choice, "key imu.non_finite")) << choice;
}

TEST(ConfigErrors, UnknownOrMistypedKey) {
  const std::string msg = LoadError(Native("", "  arww: 1\n"));
  EXPECT_TRUE(Contains(msg, "key imu_noise.arww")) << msg;
  EXPECT_TRUE(Contains(msg, "unknown")) << msg;
  const std::string top = LoadError(Native("imu_nosie:\n  arw: 1\n"));
  EXPECT_TRUE(Contains(top, "key imu_nosie")) << top;
}

TEST(ConfigErrors, EndBeforeStart) {
  const std::string text = Native().replace(Native().find("path: imu.bin"), 13,
                                            "path: imu.bin\n  start_time: 10\n  end_time: 5");
  const std::string msg = LoadError(text);
  EXPECT_TRUE(Contains(msg, "key imu.end_time")) << msg;
}

TEST(ConfigErrors, TwoNominalRotationsOrNotARotation) {
  const std::string two = Native().replace(Native().find("wheel_radius: 0.3"), 17,
                                           "wheel_radius: 0.3\n  axle_axis: +z\n  rpy_w0_b: [0, 0, 0]");
  EXPECT_TRUE(Contains(LoadError(two), "only one of")) << LoadError(two);
  const std::string bad = Native().replace(Native().find("wheel_radius: 0.3"), 17,
                                           "wheel_radius: 0.3\n  C_w0_b: [1, 0, 0, 0, 1, 0, 0, 0, 2]");
  EXPECT_TRUE(Contains(LoadError(bad), "key installation.C_w0_b")) << LoadError(bad);
  const std::string word = Native().replace(Native().find("wheel_radius: 0.3"), 17,
                                            "wheel_radius: 0.3\n  axle_axis: z");
  EXPECT_TRUE(Contains(LoadError(word), "key installation.axle_axis")) << LoadError(word);
}

// Module sections are left for their modules, which read them through the
// same reader and check their own unknown keys.
TEST(ConfigModules, ModuleSectionsAreLeftToTheirModules) {
  TempYaml f(Native("ekf:\n  gain: 2\n  typo_key: 1\n"));
  // Without naming the section, it is an unknown key.
  EXPECT_THROW(LoadRunConfig(f.path()), InputError);
  const ConfigReader root = ConfigReader::Load(f.path());
  EXPECT_NO_THROW(LoadRunConfig(root, {"ekf"}));
  const ConfigReader ekf = root.Child("ekf");
  EXPECT_DOUBLE_EQ(ekf.Number("gain", 1.0, 0.0, 10.0), 2.0);
  try {
    ekf.CheckNoUnknownKeys();
    FAIL() << "typo_key not reported";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(e.what(), "key ekf.typo_key")) << e.what();
    EXPECT_TRUE(Contains(e.what(), f.path())) << e.what();
  }
}

TEST(ConfigReaderApi, TypedAccessAndPaths) {
  TempYaml f("a:\n  n: 3\n  s: hello\n  m: [[1,0,0],[0,1,0],[0,0,1]]\n  list: [1, 2, 3, 4]\n"
             "  p: sub/file.txt\n  home: ~/x\n  yes: on\n");
  const ConfigReader r = ConfigReader::Load(f.path());
  const ConfigReader a = r.Child("a", true);
  EXPECT_EQ(a.KeyPath("n"), "a.n");
  EXPECT_EQ(a.Integer("n", 0, 0, 10), 3);
  EXPECT_EQ(a.String("s"), "hello");
  EXPECT_TRUE(a.Matrix3("m").isApprox(Mat3::Identity()));
  EXPECT_EQ(a.Numbers("list").size(), 4u);
  EXPECT_EQ(a.Path("p"), f.dir() + "/sub/file.txt");
  EXPECT_EQ(a.Path("home"), std::string(std::getenv("HOME")) + "/x");
  EXPECT_TRUE(a.Bool("yes", false));
  EXPECT_FALSE(r.Child("absent").Has("n"));
  EXPECT_THROW(r.Child("absent", true), InputError);
  EXPECT_NO_THROW(r.CheckNoUnknownKeys());
  EXPECT_EQ(ResolvePath("/abs/p", "/base"), "/abs/p");
  EXPECT_EQ(ResolvePath("rel/p", "/base"), "/base/rel/p");
}

// yaml-cpp keeps one of two equal keys silently: a duplicate is an error
// naming the file, the line of the repetition and the key path.
TEST(ConfigErrors, DuplicateKeyNamesFileLineAndKey) {
  const std::string top = LoadError(Native("output:\n  dir: a\noutput:\n  dir: b\n"));
  EXPECT_TRUE(Contains(top, "duplicate key")) << top;
  EXPECT_TRUE(Contains(top, "key output")) << top;
  EXPECT_TRUE(Contains(top, "line 14")) << top;  // the second "output:"
  EXPECT_TRUE(Contains(top, "line 12")) << top;  // the first one
  const std::string nested = LoadError(Native("", "  arw: 2\n"));
  EXPECT_TRUE(Contains(nested, "duplicate key")) << nested;
  EXPECT_TRUE(Contains(nested, "key imu_noise.arw")) << nested;
  EXPECT_TRUE(Contains(nested, "line 12")) << nested;  // the second arw
  EXPECT_TRUE(Contains(nested, "line 6")) << nested;   // the first
  // Inside a module section too (read later by the module).
  const std::string module =
      LoadError(Native("ekf:\n  gating: true\n  gating: false\n"), {"ekf"});
  EXPECT_TRUE(Contains(module, "key ekf.gating")) << module;
}

// A list, a mapping or YAML's explicit `? ` key used as a key: fuzz_config
// found yaml-cpp's bad-conversion exception escaping the unknown-key check.
TEST(ConfigErrors, ComplexKeyNamesFileAndLine) {
  const std::string explicit_key = LoadError(Native("", "  ? [a, b]\n  : 1\n"));
  EXPECT_TRUE(Contains(explicit_key, "a key must be a plain name")) << explicit_key;
  EXPECT_TRUE(Contains(explicit_key, "in imu_noise")) << explicit_key;
  const std::string nested = LoadError(Native("updates:\n  ? speed_window: 0.2\n"));
  EXPECT_TRUE(Contains(nested, "a key must be a plain name")) << nested;
  EXPECT_TRUE(Contains(nested, "line 13, key in updates")) << nested;
  const std::string top = LoadError(Native("{x: 1}: 2\n"));
  EXPECT_TRUE(Contains(top, "key at the top level")) << top;
}

// updates.speed_window: 0 silently disabled every wheel update.
TEST(ConfigErrors, ZeroSpeedWindowIsAnError) {
  const std::string msg = LoadError(Native("updates:\n  speed_window: 0\n"));
  EXPECT_TRUE(Contains(msg, "key updates.speed_window")) << msg;
  EXPECT_TRUE(Contains(msg, "> 0")) << msg;
}

// A folder where an input file is expected names the key and the path.
TEST(ConfigErrors, FolderAsInputFileNamesTheKey) {
  TempYaml f(Native("truth:\n  path: sub\n"));
  std::filesystem::create_directories(f.dir() + "/sub");
  try {
    LoadRunConfig(f.path());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(Contains(msg, "key truth.path")) << msg;
    EXPECT_TRUE(Contains(msg, f.dir() + "/sub")) << msg;
    EXPECT_TRUE(Contains(msg, "is a folder")) << msg;
  }
}

}  // namespace
}  // namespace wheelins
