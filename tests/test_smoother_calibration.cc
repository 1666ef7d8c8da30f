// wheelins_calibrate's module (smoother/calibration.h, issue 10): end to end
// on the simulator's smoke route (65 s) with a wrong installation in the
// config, and the three bad inputs. Frames, units:
// wheelins/core/conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/io.h"
#include "wheelins/core/rotation.h"
#include "wheelins/smoother/calibration.h"

namespace wheelins {
namespace smoother {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kSigmas = 3.0;
const std::string kDir = std::string(WHEELINS_SOURCE_DIR) + "/data/generated/smoke";

struct Fixture {
  RunConfig run;       // the true installation (the simulator's config)
  RunConfig wrong;     // installation zeroed, radius 3 % too large
  ImuData imu;
  TruthSeries truth;
};

Fixture Load() {
  Fixture f;
  f.run = LoadRunConfig(kDir + "/wheel_imu.yaml", {"ekf", "smoother"});
  f.wrong = f.run;
  f.wrong.installation.mount_pitch = 0.0;
  f.wrong.installation.mount_heading = 0.0;
  f.wrong.installation.lever_arm_b.setZero();
  f.wrong.installation.wheel_radius *= 1.03;
  f.imu = ReadImu(f.run.imu);
  f.truth = ReadWheelCentreReference(kDir + "/truth.txt");
  return f;
}

bool Listed(const CalibrationResult& r, const std::string& name) {
  return std::find(r.unobservable.begin(), r.unobservable.end(), name) != r.unobservable.end();
}

void ExpectWithin(const CalibrationResult& r, int i, double truth) {
  const std::string& name = r.names[static_cast<std::size_t>(i)];
  if (Listed(r, name)) return;
  EXPECT_GT(r.std[i], 0.0) << name;
  EXPECT_LT(std::abs(r.value[i] - truth), kSigmas * r.std[i])
      << name << " = " << r.value[i] << " +- " << r.std[i] << ", truth " << truth;
}

TEST(SmootherCalibration, RecoversInstallationWithReference) {
  const Fixture f = Load();
  const CalibrationResult r = Calibrate(f.wrong, ekf::EkfOptions(), SmootherOptions(),
                                        CalibrationOptions(), f.imu, &f.truth, "truth.txt");
  const WheelInstallation& t = f.run.installation;
  ExpectWithin(r, kCalMountPitch, t.mount_pitch * kRadToDeg);
  ExpectWithin(r, kCalMountHeading, t.mount_heading * kRadToDeg);
  for (int k = 0; k < 3; ++k) ExpectWithin(r, kCalLever + k, t.lever_arm_b[k]);
  ExpectWithin(r, kCalRadius, t.wheel_radius);
  // The radius and the mount are observable with a reference; the axle
  // component of the lever arm (x here) is not, from a spin about it.
  EXPECT_FALSE(Listed(r, "radius_m"));
  EXPECT_FALSE(Listed(r, "mount_pitch_deg"));
  EXPECT_TRUE(Listed(r, "lever_arm_m[0]"));
  // Correlation: unit diagonal.
  for (int i = 0; i < r.correlation.rows(); ++i) EXPECT_NEAR(r.correlation(i, i), 1.0, 1e-9);
  EXPECT_LT(r.final_cost, r.initial_cost);

  // calibrated.yaml: accepted by the config reader, holding the estimates.
  const std::string out = ::testing::TempDir() + "/calib_e2e_calibrated.yaml";
  RunConfig wrong_file = f.wrong;  // the file is the smoke config (paths resolved)
  WriteCalibratedConfig(wrong_file, r, out);
  const RunConfig back = LoadRunConfig(out, {"ekf", "smoother"});
  EXPECT_NEAR(back.installation.wheel_radius, r.installation.wheel_radius, 1e-9);
  EXPECT_NEAR(back.installation.mount_pitch, r.installation.mount_pitch, 1e-9);
  EXPECT_NEAR((back.installation.lever_arm_b - r.installation.lever_arm_b).norm(), 0.0, 1e-9);
  EXPECT_EQ(back.imu.path, f.run.imu.path);
}

TEST(SmootherCalibration, SelfCalibrationSeesTheRadiusOnlyWeakly) {
  const Fixture f = Load();
  const CalibrationResult r = Calibrate(f.wrong, ekf::EkfOptions(), SmootherOptions(),
                                        CalibrationOptions(), f.imu, nullptr, "");
  const CalibrationResult with = Calibrate(f.wrong, ekf::EkfOptions(), SmootherOptions(),
                                           CalibrationOptions(), f.imu, &f.truth, "truth.txt");
  // Without an external distance the radius comes only from the
  // accelerometers: its std is several times that with the reference.
  constexpr double kWeakFactor = 3.0;
  EXPECT_GT(r.std[kCalRadius], kWeakFactor * with.std[kCalRadius]);
  ExpectWithin(r, kCalRadius, f.run.installation.wheel_radius);
  EXPECT_NE(r.notes.find("radius"), std::string::npos);
  ExpectWithin(r, kCalMountPitch, f.run.installation.mount_pitch * kRadToDeg);
  ExpectWithin(r, kCalMountHeading, f.run.installation.mount_heading * kRadToDeg);
}

// A TUM reference of the wheel centre with its own origin and a clock 50 ms
// late: the origin offset and the time offset are estimated.
TEST(SmootherCalibration, TumReferenceWithOriginAndTimeOffset) {
  const Fixture f = Load();
  const Vec3 origin(100.0, -50.0, 3.0);
  constexpr double kClockLate = 0.05;  // [s] reference time = IMU time + 0.05
  constexpr std::size_t kDecimation = 5;
  Trajectory tum;
  for (std::size_t i = 0; i < f.truth.size(); i += kDecimation) {
    TrajectoryPoint p;
    p.t = f.truth[i].t + kClockLate;
    p.p_n = f.truth[i].p_wheel_n + origin;
    tum.push_back(p);
  }
  const std::string path = ::testing::TempDir() + "/calib_reference_tum.txt";
  WriteTrajectory(path, tum, TrajectoryFormat::kTum);
  const TruthSeries ref = ReadWheelCentreReference(path);
  ASSERT_EQ(ref.size(), tum.size());
  CalibrationOptions o;
  o.estimate_time_offset = true;
  const CalibrationResult r =
      Calibrate(f.wrong, ekf::EkfOptions(), SmootherOptions(), o, f.imu, &ref, path);
  ASSERT_EQ(r.names.size(), static_cast<std::size_t>(kCalTimeOffset + 1));
  ExpectWithin(r, kCalTimeOffset, -kClockLate);  // reference time + t_d = IMU time
  ExpectWithin(r, kCalRadius, f.run.installation.wheel_radius);
  ExpectWithin(r, kCalMountHeading, f.run.installation.mount_heading * kRadToDeg);
  // The run starts at the config's initial position (the truth's within
  // its 5 cm std): the origin offset is the reference's shift.
  constexpr double kOriginTolerance = 0.1;  // [m]
  EXPECT_LT((r.origin_offset - origin).norm(), kOriginTolerance);
}

TEST(SmootherCalibration, ReferenceWithoutOverlapIsRefused) {
  const Fixture f = Load();
  TruthSeries late = f.truth;
  for (TruthRecord& rec : late) rec.t += 1.0e5;
  try {
    Calibrate(f.wrong, ekf::EkfOptions(), SmootherOptions(), CalibrationOptions(), f.imu, &late,
              "late.txt");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not overlap"), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "late.txt");
  }
}

TEST(SmootherCalibration, ReferenceOfAnotherPointIsRefused) {
  const Fixture f = Load();
  TruthDescription antenna;
  antenna.point = "GNSS antenna";
  const std::string path = ::testing::TempDir() + "/calib_reference_antenna.txt";
  WriteTruth(path, f.truth, antenna);
  try {
    ReadWheelCentreReference(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wheel centre"), std::string::npos) << e.what();
  }
}

TEST(SmootherCalibration, ReferenceNotInNedAxesIsRefused) {
  const Fixture f = Load();
  TruthSeries rotated = f.truth;
  const Mat3 R = Rz(30.0 / kRadToDeg);
  for (TruthRecord& rec : rotated) {
    rec.p_wheel_n = R * rec.p_wheel_n;
    rec.v_wheel_n = R * rec.v_wheel_n;
  }
  try {
    Calibrate(f.wrong, ekf::EkfOptions(), SmootherOptions(), CalibrationOptions(), f.imu,
              &rotated, "rotated.txt");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("NED"), std::string::npos) << e.what();
  }
}

TEST(SmootherCalibration, StandStillIsRefused) {
  Fixture f = Load();
  ImuData still = f.imu;
  // The smoke route stands still for its first initial.static_duration s.
  const double t_end = still.samples.front().t + 0.8 * 10.0;
  still.samples.erase(std::remove_if(still.samples.begin(), still.samples.end(),
                                     [t_end](const ImuSample& s) { return s.t > t_end; }),
                      still.samples.end());
  ASSERT_GT(still.samples.size(), 100u);
  try {
    Calibrate(f.wrong, ekf::EkfOptions(), SmootherOptions(), CalibrationOptions(), still, nullptr,
              "");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing observable"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace smoother
}  // namespace wheelins
