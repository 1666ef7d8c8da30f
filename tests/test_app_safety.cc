// The programs on bad input, run as a user would (issue 13, finding 3): a
// short smoke dataset (tests/support) written with the core writers, then
// mutated: huge and impossible IMU values, folders given as files, a full
// disk (/dev/full), a locked output folder, odd configuration values. Every
// case must end with a clear message and the documented exit status: no
// crash, no hang, no NUL bytes, no exit 0 with non-finite output.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "smoke_motion.h"
#include "wheelins/core/io.h"
#include "wheelins/core/output_file.h"

#ifndef WHEELINS_RUN_BIN
#error "WHEELINS_RUN_BIN (path of wheelins_run) must be defined"
#endif
#ifndef WHEELINS_SCORE_BIN
#error "WHEELINS_SCORE_BIN (path of wheelins_score) must be defined"
#endif

namespace wheelins {
namespace {

namespace fs = std::filesystem;

// A run that takes longer than this is a hang (the smoke run takes < 1 s).
constexpr int kTimeoutSeconds = 60;
// Exit status of `timeout` when it had to stop the program.
constexpr int kTimedOut = 124;
constexpr int kExitBadInput = 1;
constexpr double kStaticUsed = 4.5;        // [s] of the 5 s static start
constexpr std::size_t kMutatedSample = 3000;  // t = 15 s, while rolling

struct AppResult {
  int status = -1;  // exit status; -1 when killed by a signal
  std::string output;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Runs `command` (stdout and stderr captured) under `timeout`.
AppResult RunCommand(const std::string& command, const std::string& log) {
  const std::string cmd = "timeout " + std::to_string(kTimeoutSeconds) + " " + command + " > " +
                          log + " 2>&1";
  AppResult r;
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.output = ReadAll(log);
  return r;
}

// The smoke motion as files: wheel_imu.bin, truth.txt and a native config.
class SmokeFiles {
 public:
  SmokeFiles() {
    dir_ = fs::path(::testing::TempDir()) /
           ("wheelins_app_safety_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    data_ = test::MakeSmokeDataset();
    WriteTruth(Path("truth.txt"), data_.truth);
  }
  ~SmokeFiles() { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  ImuSeries& imu() { return data_.imu; }

  // Writes the (possibly mutated) IMU file and a config with `extra` lines
  // appended to the named sections; returns the config path.
  std::string WriteConfig(const std::string& imu_extra = "", const std::string& top_extra = "",
                          bool with_truth = true, const std::string& updates_extra = "") {
    WriteWheelInsImuBinary(Path("wheel_imu.bin"), data_.imu);
    const TruthRecord& t0 = data_.truth.front();
    std::ostringstream c;
    c.precision(17);
    c << "imu:\n  path: wheel_imu.bin\n  rate: " << data_.options.rate << "\n" << imu_extra;
    if (with_truth) c << "truth:\n  path: truth.txt\n";
    c << "imu_noise:\n  arw: 0.24\n  vrw: 3\n  gb_std: 50\n  ab_std: 2000\n  gs_std: 50\n"
      << "  as_std: 500\n  corr_time: 1\n"
      << "initial:\n  position: [" << t0.p_imu_n.x() << ", " << t0.p_imu_n.y() << ", "
      << t0.p_imu_n.z() << "]\n  attitude_std: [1, 1, 0.1]\n  vehicle_heading: "
      << t0.rpy_vehicle.z() * kRadToDeg << "\n  static_duration: " << kStaticUsed << "\n"
      << "installation:\n  axle_direction: right\n  wheel_radius: "
      << data_.options.installation.wheel_radius << "\n"
      << "updates:\n  interval: 0.5\n" << updates_extra << top_extra;
    const std::string path = Path("run.yaml");
    std::ofstream(path) << c.str();
    return path;
  }

  AppResult Run(const std::string& config, const std::string& out_dir) const {
    return RunCommand(std::string(WHEELINS_RUN_BIN) + " --config " + config + " --output " + out_dir,
                      Path("log.txt"));
  }

 private:
  static int counter_;
  fs::path dir_;
  test::SmokeDataset data_;
};
int SmokeFiles::counter_ = 0;

// Every row of a trajectory file parses and is finite, and it has no NUL.
void ExpectCleanTrajectory(const std::string& path) {
  const std::string text = ReadAll(path);
  ASSERT_FALSE(text.empty()) << path;
  EXPECT_EQ(text.find('\0'), std::string::npos) << path << " holds NUL bytes";
  EXPECT_EQ(text.find("nan"), std::string::npos) << path << " holds NaN";
  const Trajectory t = ReadTrajectory(path, TrajectoryFormat::kWheelInsTraj);  // throws on garbage
  EXPECT_GT(t.size(), 1000u) << path;
}

TEST(AppSafety, CleanSmokeRunSucceeds) {
  SmokeFiles f;
  const std::string out = f.Path("out");
  const AppResult r = f.Run(f.WriteConfig(), out);
  ASSERT_EQ(r.status, 0) << r.output;
  ExpectCleanTrajectory(out + "/traj.txt");
  EXPECT_TRUE(fs::exists(out + "/scores.json"));
  EXPECT_TRUE(fs::exists(out + "/summary.txt"));
}

// The fuzz finding: one finite but huge accelerometer value overflowed the
// trajectory writer (NUL bytes at 1e50, a hang at 1e300, a double free at
// 5.69e307). Now such a record is impossible input: an error naming the
// file and the record, or dropped with non_finite: drop.
TEST(AppSafety, HugeAccelerometerValueIsAnErrorNamingTheRecord) {
  for (const double huge : {1e50, 1e300, 5.69e307}) {
    SmokeFiles f;
    f.imu()[kMutatedSample].accel.x() = huge;
    const std::string out = f.Path("out");
    const AppResult r = f.Run(f.WriteConfig(), out);
    ASSERT_NE(r.status, kTimedOut) << huge << ": hang";
    ASSERT_EQ(r.status, kExitBadInput) << huge << ": " << r.output;
    EXPECT_TRUE(Contains(r.output, f.Path("wheel_imu.bin") + ": record " +
                                       std::to_string(kMutatedSample + 1)))
        << r.output;
    EXPECT_TRUE(Contains(r.output, "accel x")) << r.output;
    if (fs::exists(out + "/traj.txt")) {
      EXPECT_EQ(ReadAll(out + "/traj.txt").find('\0'), std::string::npos) << huge;
    }
  }
}

TEST(AppSafety, HugeValuesDroppedOnRequestGiveACleanRun) {
  for (const double huge : {1e50, 1e300, 5.69e307}) {
    SmokeFiles f;
    f.imu()[kMutatedSample].accel.x() = huge;
    f.imu()[kMutatedSample + 100].gyro.y() = -huge;
    const std::string out = f.Path("out");
    const AppResult r = f.Run(f.WriteConfig("  non_finite: drop\n"), out);
    ASSERT_EQ(r.status, 0) << huge << ": " << r.output;
    EXPECT_TRUE(Contains(r.output, "dropped 2 record(s)")) << r.output;
    ExpectCleanTrajectory(out + "/traj.txt");
  }
}

// Rates far beyond any gyro (1e10 rad/s, 1e300 rad/s) without a truth file
// gave exit 0, NaN rows and "distance nan".
TEST(AppSafety, ImpossibleGyroWithoutTruthIsAnError) {
  for (const double rate : {1e10, 1e300}) {
    SmokeFiles f;
    f.imu()[kMutatedSample].gyro.z() = rate;
    const std::string out = f.Path("out");
    const AppResult r = f.Run(f.WriteConfig("", "", /*with_truth=*/false), out);
    ASSERT_EQ(r.status, kExitBadInput) << rate << ": " << r.output;
    EXPECT_TRUE(Contains(r.output, "record " + std::to_string(kMutatedSample + 1))) << r.output;
    EXPECT_TRUE(Contains(r.output, "gyro z")) << r.output;
  }
}

// Plausible samples (below the input limits) that still drive the state to
// an impossible speed: the run stops, naming the time, with a non-zero exit.
TEST(AppSafety, ImpossibleStateStopsTheRunNamingTheTime) {
  SmokeFiles f;
  // 2 s of 5000 m/s^2 along the IMU x axis (the axle, which does not spin):
  // 10 km/s sideways in the filter.
  constexpr double kForce = 5000.0;
  for (std::size_t k = kMutatedSample; k < kMutatedSample + 400; ++k) f.imu()[k].accel.x() += kForce;
  const std::string out = f.Path("out");
  const AppResult r = f.Run(f.WriteConfig(), out);
  ASSERT_NE(r.status, 0) << r.output;
  ASSERT_NE(r.status, kTimedOut);
  EXPECT_TRUE(Contains(r.output, "t = ")) << r.output;
  EXPECT_TRUE(Contains(r.output, "speed")) << r.output;
}

// A folder given where a file is expected: a clear error naming the key and
// the path (it was an uncaught std::length_error).
TEST(AppSafety, FolderAsInputFileNamesTheKey) {
  SmokeFiles f;
  const std::string folder = f.Path("a_folder");
  fs::create_directories(folder);
  const std::string good = f.WriteConfig();
  const std::string text = ReadAll(good);
  struct Case {
    std::string from, to, key;
  };
  const Case cases[] = {
      {"path: wheel_imu.bin", "path: " + folder, "imu.path"},
      {"path: truth.txt", "path: " + folder, "truth.path"},
      {"path: truth.txt", "path: truth.txt\nodometer:\n  path: " + folder, "odometer.path"},
  };
  for (const Case& c : cases) {
    std::string mutated = text;
    mutated.replace(mutated.find(c.from), c.from.size(), c.to);
    const std::string config = f.Path("folder.yaml");
    std::ofstream(config) << mutated;
    const AppResult r = f.Run(config, f.Path("out"));
    EXPECT_EQ(r.status, kExitBadInput) << c.key << ": " << r.output;
    EXPECT_TRUE(Contains(r.output, c.key)) << r.output;
    EXPECT_TRUE(Contains(r.output, folder)) << r.output;
  }
  // wheelins_score --truth FOLDER.
  const AppResult s = RunCommand(std::string(WHEELINS_SCORE_BIN) + " --estimate " +
                                     f.Path("truth.txt") + " --truth " + folder,
                                 f.Path("score_log.txt"));
  EXPECT_EQ(s.status, kExitBadInput) << s.output;
  EXPECT_TRUE(Contains(s.output, "--truth")) << s.output;
  EXPECT_TRUE(Contains(s.output, folder)) << s.output;
  // The configuration itself a folder.
  const AppResult cfg = f.Run(folder, f.Path("out"));
  EXPECT_EQ(cfg.status, kExitBadInput) << cfg.output;
  EXPECT_TRUE(Contains(cfg.output, folder)) << cfg.output;
}

// A full disk: each output file in turn a symlink to /dev/full. The run
// must fail naming that file (summary.txt and scores.json were unchecked).
TEST(AppSafety, FullDiskFailsNamingTheFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  SmokeFiles f;
  const std::string config = f.WriteConfig();
  for (const char* name : {"summary.txt", "scores.json", "traj.txt", "std.txt", "vehicle_tum.txt"}) {
    const std::string out = f.Path(std::string("out_") + name);
    fs::create_directories(out);
    fs::create_symlink("/dev/full", out + "/" + name);
    const AppResult r = f.Run(config, out);
    EXPECT_EQ(r.status, kExitBadInput) << name << ": " << r.output;
    EXPECT_TRUE(Contains(r.output, out + "/" + name)) << r.output;
    EXPECT_TRUE(Contains(r.output, "No space left on device")) << r.output;
  }
  // wheelins_score --json onto a full disk.
  const std::string traj = f.Path("out_summary.txt/traj.txt");
  const AppResult s = RunCommand(std::string(WHEELINS_SCORE_BIN) + " --estimate " + traj +
                                     " --truth " + f.Path("truth.txt") + " --json /dev/full",
                                 f.Path("score_log.txt"));
  EXPECT_EQ(s.status, kExitBadInput) << s.output;
  EXPECT_TRUE(Contains(s.output, "/dev/full")) << s.output;
}

// Another run holds the output folder: refused, naming the folder.
TEST(AppSafety, LockedOutputFolderIsRefused) {
  SmokeFiles f;
  const std::string config = f.WriteConfig();
  const std::string out = f.Path("out");
  {
    const OutputFolderLock held(out);
    const AppResult r = f.Run(config, out);
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    EXPECT_TRUE(Contains(r.output, out)) << r.output;
    EXPECT_TRUE(Contains(r.output, "in use by another run")) << r.output;
    EXPECT_FALSE(fs::exists(out + "/traj.txt"));
  }
  const AppResult free_again = f.Run(config, out);
  EXPECT_EQ(free_again.status, 0) << free_again.output;
}

// Two runs started together into one folder: each either completes alone or
// is refused; the files are never interleaved (they were, 6 times out of 6).
TEST(AppSafety, TwoConcurrentRunsNeverInterleave) {
  SmokeFiles f;
  const std::string config = f.WriteConfig();
  const std::string out = f.Path("out");
  const std::string run = std::string(WHEELINS_RUN_BIN) + " --config " + config + " --output " + out;
  const std::string cmd = "(" + run + " > " + f.Path("a.log") + " 2>&1; echo $? > " +
                          f.Path("a.rc") + ") & (" + run + " > " + f.Path("b.log") +
                          " 2>&1; echo $? > " + f.Path("b.rc") + ") & wait";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const int a = std::stoi(ReadAll(f.Path("a.rc")));
  const int b = std::stoi(ReadAll(f.Path("b.rc")));
  EXPECT_TRUE(a == 0 || b == 0) << ReadAll(f.Path("a.log")) << ReadAll(f.Path("b.log"));
  for (const auto& [rc, log] : {std::make_pair(a, f.Path("a.log")), std::make_pair(b, f.Path("b.log"))}) {
    if (rc != 0) {
      EXPECT_EQ(rc, kExitBadInput);
      EXPECT_TRUE(Contains(ReadAll(log), "in use by another run")) << ReadAll(log);
    }
  }
  ExpectCleanTrajectory(out + "/traj.txt");
  const std::string summary = ReadAll(out + "/summary.txt");
  const std::size_t at = summary.find("epochs written: ");
  ASSERT_NE(at, std::string::npos) << summary;
  const std::size_t epochs = std::stoul(summary.substr(at + 16));
  EXPECT_EQ(ReadTrajectory(out + "/traj.txt", TrajectoryFormat::kWheelInsTraj).size(), epochs);
}

// updates.speed_window: 0 silently disabled every wheel update.
TEST(AppSafety, ZeroSpeedWindowIsAnError) {
  SmokeFiles f;
  const AppResult r = f.Run(f.WriteConfig("", "", true, "  speed_window: 0\n"), f.Path("out"));
  EXPECT_EQ(r.status, kExitBadInput) << r.output;
  EXPECT_TRUE(Contains(r.output, "updates.speed_window")) << r.output;
}

// ekf.stationary.window: 0 was blamed on initial.static_duration.
TEST(AppSafety, ZeroStationaryWindowNamesItsKey) {
  SmokeFiles f;
  const AppResult r =
      f.Run(f.WriteConfig("", "ekf:\n  stationary:\n    window: 0\n"), f.Path("out"));
  EXPECT_EQ(r.status, kExitBadInput) << r.output;
  EXPECT_TRUE(Contains(r.output, "ekf.stationary.window")) << r.output;
  EXPECT_FALSE(Contains(r.output, "static_duration")) << r.output;
}

}  // namespace
}  // namespace wheelins
