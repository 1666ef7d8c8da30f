// importers: the DOT and GNSS readers on the hand-made bad-row samples
// (tests/data/wid_sample/README.md), the time alignment on synthetic signals
// with a known offset, and the wheel-geometry estimates on synthetic wheel
// motion built from conventions.h.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "wheelins/core/error.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/importers/time_alignment.h"
#include "wheelins/estimation/wheel_geometry.h"
#include "wheelins/importers/wid_dataset.h"
#include "wheelins/importers/wid_gnss.h"
#include "wheelins/importers/xsens_dot.h"

namespace wheelins {
namespace importers {
namespace {

const std::string kSampleDir = std::string(WHEELINS_TEST_DATA_DIR) + "/wid_sample/";
constexpr double kUs = 1e-6;
constexpr double kClock = 4294967296.0;  // 2^32 us

// Raw SampleTimeFine of the kept rows of IMU_bad.csv (see its README).
constexpr double kOriginRaw = 4294950000.0;
constexpr double kKeptRaw[] = {4294958333.0, 4294966666.0, 7703.0, 57701.0, 1557701.0, 1566034.0};

double ElapsedSeconds(double raw) { return std::fmod(raw - kOriginRaw + kClock, kClock) * kUs; }

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// Impossible fixes are dropped as out_of_range, never passed on: a height
// of -1e300 m (found by scripts/fuzz_apps.py) gave non-finite positions in
// truth.txt and config.yaml with exit 0.
TEST(WidGnss, ImpossibleHeightOrLatitudeIsDroppedAsOutOfRange) {
  std::string text = "Timestamp,Lat_GNSS,Long_GNSS,Height_GNSS\n";
  for (int i = 0; i < 40; ++i) {
    const double lat = 32.7655346 + 1e-5 * (i / 5);
    std::string h = "457.79";
    if (i == 12) h = "-1e300";
    if (i == 13) h = "2e4";
    text += std::to_string(0.1 * i) + "," + (i == 20 ? std::string("91.0") : std::to_string(lat)) +
            ",35.0136362," + h + "\n";
  }
  const WidGnss g = ReadWidGnssCsv(WriteTemp("gnss_impossible.csv", text));
  EXPECT_EQ(g.out_of_range, 3);
  EXPECT_EQ(g.rows_kept, 37);
  for (const GnssEpoch& e : g.epochs) {
    EXPECT_TRUE(std::isfinite(e.position.h));
    EXPECT_LT(std::abs(e.position.h - 457.79), 1e-9);
  }
}

TEST(XsensDot, BadRowsAreDroppedAndCountedPerReason) {
  const DotRecording rec = ReadXsensDotCsv(kSampleDir + "IMU_bad.csv");
  EXPECT_EQ(rec.rows_read, 13);
  EXPECT_TRUE(rec.has_status);
  EXPECT_EQ(rec.drops.dummy_zero, 1);
  EXPECT_EQ(rec.drops.non_finite, 2);
  EXPECT_EQ(rec.drops.bad_status, 1);
  EXPECT_EQ(rec.drops.malformed, 2);
  EXPECT_EQ(rec.drops.time_order, 1);
  EXPECT_EQ(rec.samples.size() + rec.drops.Total(), static_cast<std::size_t>(rec.rows_read));
  // Each drop names its file line.
  const std::vector<std::pair<int, std::string>> expected = {
      {3, "dummy_zero"}, {7, "non_finite"}, {8, "non_finite"}, {9, "bad_status"},
      {10, "malformed"}, {11, "malformed"}, {15, "time_order"}};
  ASSERT_EQ(rec.dropped.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(rec.dropped[i].line, expected[i].first);
    EXPECT_EQ(rec.dropped[i].reason, expected[i].second);
  }
  for (const ImuSample& s : rec.samples) EXPECT_TRUE(s.gyro.allFinite() && s.accel.allFinite());
}

TEST(XsensDot, TimeUnwrapsTheCounterFromTheFirstRowAndUnitsAreSi) {
  const DotRecording rec = ReadXsensDotCsv(kSampleDir + "IMU_bad.csv");
  ASSERT_EQ(rec.samples.size(), std::size(kKeptRaw));
  EXPECT_EQ(rec.first_sample_time_fine, static_cast<std::uint32_t>(kOriginRaw));
  EXPECT_EQ(rec.wraps, 1);
  for (std::size_t i = 0; i < rec.samples.size(); ++i) {
    EXPECT_NEAR(rec.samples[i].t, ElapsedSeconds(kKeptRaw[i]), 1e-12) << i;
    const double dt_expected = i == 0 ? 0.0 : ElapsedSeconds(kKeptRaw[i]) - ElapsedSeconds(kKeptRaw[i - 1]);
    EXPECT_NEAR(rec.samples[i].dt, dt_expected, 1e-12) << i;
  }
  // Columns by name (Gyr_* come before Acc_* in this file); deg/s -> rad/s.
  const ImuSample& s = rec.samples.front();
  EXPECT_NEAR(s.gyro.x(), 10.0 * kDegToRad, 1e-15);
  EXPECT_NEAR(s.gyro.z(), -20.0 * kDegToRad, 1e-15);
  EXPECT_DOUBLE_EQ(s.accel.x(), 1.0);
  EXPECT_DOUBLE_EQ(s.accel.z(), 9.8);
}

TEST(XsensDot, GapIsKeptAndFoundByTheCoreValidation) {
  const DotRecording rec = ReadXsensDotCsv(kSampleDir + "IMU_bad.csv");
  ImuCheckOptions check;
  check.max_gap = 0.1;
  const ImuData data = ValidateImu(rec.path, rec.samples, check);
  ASSERT_EQ(data.gaps.size(), 1u);
  EXPECT_NEAR(data.gaps[0].length(), (kKeptRaw[4] - kKeptRaw[3]) * kUs, 1e-12);
  EXPECT_TRUE(data.AfterGap(data.gaps[0].index));
  EXPECT_EQ(data.samples.size(), rec.samples.size());
}

TEST(XsensDot, MissingColumnAndMissingFileAreInputErrors) {
  const std::string path = WriteTemp("dot_missing_gyr.csv",
                                     "sep=,\nPacketCounter,SampleTimeFine,Acc_X,Acc_Y,Acc_Z,Gyr_X,Gyr_Y,\n"
                                     "0, 1, 1, 2, 3, 4, 5,\n");
  try {
    ReadXsensDotCsv(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.where(), "line 2");
    EXPECT_NE(std::string(e.what()).find("Gyr_Z"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadXsensDotCsv(kSampleDir + "no_such_file.csv"), InputError);
  const std::string only_bad = WriteTemp("dot_only_bad.csv",
                                         "SampleTimeFine,Acc_X,Acc_Y,Acc_Z,Gyr_X,Gyr_Y,Gyr_Z\n"
                                         "1,0,0,0,0,0,0\n2,nan,0,0,0,0,0\n");
  EXPECT_THROW(ReadXsensDotCsv(only_bad), InputError);  // no valid row at all
}

TEST(WidGnss, RowClockAndUpdateEpochs) {
  const WidGnss g = ReadWidGnssCsv(kSampleDir + "GNSS.csv");
  const GnssReadOptions defaults;
  EXPECT_EQ(g.rows_read, 211);
  EXPECT_EQ(g.non_finite, 1);
  EXPECT_EQ(g.malformed, 1);
  EXPECT_EQ(g.rows_kept, 209);
  // Changes at rows 3, 23, 43, 123, 143, 203; a standstill filled at 63, 83,
  // 103; the hold 143..203 ends in a 5 m jump (outage, nothing filled); row 0
  // is followed by a change within 1.5 periods (not an epoch).
  const std::vector<int> rows = {3, 23, 43, 63, 83, 103, 123, 143, 203};
  ASSERT_EQ(g.epochs.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(g.epochs[i].row, rows[i]);
    EXPECT_DOUBLE_EQ(g.epochs[i].t, rows[i] * defaults.row_period);  // not Timestamp
    const bool filled = rows[i] == 63 || rows[i] == 83 || rows[i] == 103;
    EXPECT_EQ(g.epochs[i].filled, filled) << rows[i];
  }
  EXPECT_EQ(g.change_epochs, 6);
  EXPECT_EQ(g.filled_epochs, 3);
  EXPECT_EQ(g.held_outages, 1);
  EXPECT_EQ(g.gyro_rate.size(), static_cast<std::size_t>(g.rows_kept));  // one rate per kept row
}

TEST(WidGnss, LocalNedAboutTheFirstEpoch) {
  const WidGnss g = ReadWidGnssCsv(kSampleDir + "GNSS.csv");
  Geodetic origin;
  const TruthSeries ref = ToLocalNed(g, &origin);
  ASSERT_EQ(ref.size(), g.epochs.size());
  EXPECT_EQ(origin.lat, g.epochs.front().position.lat);
  EXPECT_LT(ref.front().p_wheel_n.norm(), 1e-9);
  // 1e-5 deg of latitude northwards: M(lat) * dlat, M the meridian radius.
  const double lat = origin.lat, s2 = std::sin(lat) * std::sin(lat);
  const double M = kWgs84A * (1.0 - kWgs84E2) / std::pow(1.0 - kWgs84E2 * s2, 1.5);
  const double north = (M + origin.h) * 1e-5 * kDegToRad;
  EXPECT_NEAR(ref[1].p_wheel_n.x(), north, 1e-4);
  EXPECT_NEAR(ref[1].p_wheel_n.y(), 0.0, 1e-6);
  EXPECT_NEAR(ref[1].distance, north, 1e-4);
  EXPECT_NEAR(ref[1].v_wheel_n.x(), 2.0 * north / (ref[2].t - ref[0].t), 1e-3);
  // No attitude in the file: the vehicle attitude is the course over ground
  // (due north here, level), the IMU attitude is not available.
  for (const TruthRecord& r : ref) {
    EXPECT_LT(r.rpy_vehicle.norm(), 1e-6);
    EXPECT_TRUE(std::isnan(r.rpy_imu.x()));
  }
}

// A smooth speed profile: stops and drives of a few seconds.
double Profile(double t) {
  return std::max(0.0, 5.0 * std::sin(0.21 * t) + 3.0 * std::sin(0.53 * t + 1.0) + 2.0 * std::sin(1.1 * t));
}

TEST(TimeAlignment, RecoversAKnownOffsetToAFractionOfTheGrid) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (const double L : {-7.3637, -0.2712, 0.0, 0.0934, 12.345}) {
    ScalarSeries sensor, ref;
    constexpr double kSensorDt = 1.0 / 120.0, kRefDt = 0.2, kLength = 140.0;
    for (double ts = 0.0; ts < kLength; ts += kSensorDt) {
      sensor.t.push_back(ts);
      sensor.value.push_back(Profile(ts - L) + noise(rng));  // t_ref = t_sensor - L
    }
    for (double tr = 0.0; tr < kLength; tr += kRefDt) {
      ref.t.push_back(tr);
      ref.value.push_back(Profile(tr));
    }
    const AlignmentResult a = EstimateTimeOffset(sensor, ref);
    EXPECT_NEAR(a.offset, L, 0.005) << L;
    EXPECT_GT(a.peak_correlation, 0.95);
    EXPECT_NEAR(a.offset_first_half, L, 0.01);
    EXPECT_NEAR(a.offset_second_half, L, 0.01);
    EXPECT_LT(std::abs(a.HalfDifference()), 0.02);
  }
}

TEST(TimeAlignment, TooShortSignalsAreRejected) {
  ScalarSeries a{{0.0, 0.01}, {1.0, 2.0}};
  EXPECT_THROW(EstimateTimeOffset(a, a), std::invalid_argument);
}

// Synthetic wheel IMU: vehicle drives north at speed v(t), the wheel rolls
// without slip, the IMU's axle axis is b-axis `axis` pointing to the vehicle
// side `dir` (conventions.h: forward rolling spins at AxleSign * v / r ...).
ImuSeries RollingWheel(int axis, AxleDirection dir, double radius, const Vec3& p_b,
                       double* distance) {
  constexpr double kRate = 120.0, kLength = 60.0;
  const Vec3 e = Vec3::Unit(axis);
  ImuSeries imu;
  double alpha = 0.0;
  *distance = 0.0;
  for (double t = 0.0; t < kLength; t += 1.0 / kRate) {
    const double v = Profile(t), v_dot = (Profile(t + 1e-4) - Profile(t - 1e-4)) / 2e-4;
    // v = AxleSign * r * omega_spin  =>  omega_spin = v / (AxleSign r).
    const double spin = v / (AxleSign(dir) * radius);
    const double spin_dot = v_dot / (AxleSign(dir) * radius);
    ImuSample s;
    s.t = t;
    s.dt = imu.empty() ? 0.0 : 1.0 / kRate;
    s.gyro = spin * e;
    // Specific force: centripetal/tangential of the offset p_b plus gravity
    // rotating in the wheel plane (magnitude g) and the forward acceleration.
    const Vec3 w = s.gyro, w_dot = spin_dot * e;
    const Vec3 rigid = w_dot.cross(p_b) + w.cross(w.cross(p_b));
    const Vec3 u = Vec3::Unit((axis + 1) % 3), n = Vec3::Unit((axis + 2) % 3);
    const Vec3 rotating = (kDefaultGravity * std::cos(alpha) + v_dot * std::sin(alpha)) * u +
                          (kDefaultGravity * std::sin(alpha) - v_dot * std::cos(alpha)) * n;
    s.accel = rotating + rigid;
    imu.push_back(s);
    alpha += spin / kRate;
    *distance += v / kRate;
  }
  return imu;
}

TEST(WheelGeometry, AxleAxisAndDirectionFromTheData) {
  for (int axis = 0; axis < 3; ++axis)
    for (const AxleDirection dir : {AxleDirection::kRight, AxleDirection::kLeft}) {
      double distance = 0.0;
      const ImuSeries imu = RollingWheel(axis, dir, 0.3, Vec3::Zero(), &distance);
      const estimation::AxleEstimate a = estimation::DetectAxle(imu);
      EXPECT_EQ(a.axis, axis);
      EXPECT_EQ(a.direction, dir);
      EXPECT_GT(a.energy_fraction, 0.99);
      EXPECT_LT((a.axle_b - Vec3::Unit(axis)).norm(), 1e-15);
      EXPECT_NEAR(a.C_w0_b.determinant(), 1.0, 1e-15);
      EXPECT_LT((a.C_w0_b * Vec3::Unit(axis) - Vec3::UnitX()).norm(), 1e-15);
      // The detected installation turns the gyro back into the forward speed.
      WheelInstallation inst;
      inst.C_w0_b = a.C_w0_b;
      inst.axle = a.direction;
      inst.wheel_radius = 0.3;
      const std::size_t k = imu.size() / 3;
      EXPECT_NEAR(inst.WheelSpeed(imu[k].gyro), Profile(imu[k].t), 1e-9);
    }
}

// Reference north track with the same speed profile, 5 Hz.
TruthSeries NorthTrack(double heading) {
  TruthSeries ref;
  double s = 0.0;
  constexpr double kDt = 0.2;
  for (double t = 0.0; t < 60.0; t += kDt) {
    TruthRecord r;
    r.t = t;
    r.p_wheel_n = Vec3(std::cos(heading) * s, std::sin(heading) * s, 0.0);
    r.distance = s;
    r.v_wheel_n = Vec3(std::cos(heading), std::sin(heading), 0.0) * Profile(t);
    ref.push_back(r);
    // Exact integral is not needed: the same rule as the IMU (fine steps).
    for (int i = 0; i < 100; ++i) s += Profile(t + i * kDt / 100.0) * kDt / 100.0;
  }
  return ref;
}

TEST(WheelGeometry, ImpliedRadiusAndInitialHeading) {
  constexpr double kRadius = 0.2913;
  double distance = 0.0;
  const ImuSeries imu = RollingWheel(2, AxleDirection::kLeft, kRadius, Vec3::Zero(), &distance);
  const double heading = -64.5 * kDegToRad;
  const TruthSeries ref = NorthTrack(heading);
  const estimation::RadiusEstimate r = estimation::ImpliedRadius(imu, Vec3::UnitZ(), 0.0, ref, -1.0);  // no standstill
  EXPECT_NEAR(r.radius, kRadius, 2e-3 * kRadius);
  const estimation::HeadingEstimate h = estimation::InitialHeading(ref, 5.0);
  ASSERT_TRUE(h.found);
  EXPECT_NEAR(h.heading, heading, 1e-9);
  EXPECT_GE(h.distance, 5.0);
  EXPECT_GT(estimation::FirstMotionTime(ref, 0.2), 0.0);
}

TEST(WheelGeometry, LeverArmFromTheCentripetalAcceleration) {
  const Vec3 p_b(0.12, -0.09, 0.0);  // IMU position from the wheel centre, axle z
  double distance = 0.0;
  const ImuSeries imu = RollingWheel(2, AxleDirection::kRight, 0.29, p_b, &distance);
  const estimation::LeverArmEstimate l = estimation::EstimateLeverArm(imu, Vec3::UnitZ(), 2.0);
  ASSERT_TRUE(l.valid);
  EXPECT_LT((l.lever_arm_b - (-p_b)).norm(), 5e-3) << l.lever_arm_b.transpose();
  // A hub IMU: close to zero.
  const ImuSeries hub = RollingWheel(2, AxleDirection::kRight, 0.29, Vec3::Zero(), &distance);
  EXPECT_LT(estimation::EstimateLeverArm(hub, Vec3::UnitZ(), 2.0).lever_arm_b.norm(), 5e-3);
}

// A wheel IMU whose spin axis is tilted from its nominal z axle by a known
// mounting (pitch, heading), with a constant gyro bias and a standstill: the
// estimate recovers the angles, and the installation built from them maps
// the measured spin axis onto the wheel x axis (conventions.h).
TEST(WheelGeometry, MountAnglesFromTheSpinAxis) {
  constexpr double kPitch = -5.1 * kDegToRad, kHeading = 1.3 * kDegToRad;
  constexpr double kRate = 120.0, kStatic = 5.0, kLength = 40.0, kSpin = 15.0;  // rad/s
  const Vec3 bias(0.03, -0.02, 0.01);  // rad/s, a DOT-like bias
  WheelInstallation truth;
  truth.C_w0_b = estimation::AxleAxisRotation(2);
  truth.mount_pitch = kPitch;
  truth.mount_heading = kHeading;
  const Vec3 a_true = truth.axle_b();
  ImuSeries imu;
  for (double t = 0.0; t < kLength; t += 1.0 / kRate) {
    ImuSample s;
    s.t = t;
    s.dt = imu.empty() ? 0.0 : 1.0 / kRate;
    const double spin = t < kStatic ? 0.0 : -kSpin * std::min(1.0, (t - kStatic) / 5.0);
    s.gyro = spin * a_true + bias;
    imu.push_back(s);
  }
  estimation::AxleEstimate axle = estimation::DetectAxle(imu);
  ASSERT_EQ(axle.axis, 2);
  const estimation::MountEstimate m = estimation::EstimateMountAngles(imu, axle, kStatic, 2.0);
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.mount_pitch, kPitch, 1e-9);
  EXPECT_NEAR(m.mount_heading, kHeading, 1e-9);
  EXPECT_NEAR(m.tilt, std::acos(a_true.z()), 1e-9);
  WheelInstallation est;
  est.C_w0_b = axle.C_w0_b;
  est.mount_pitch = m.mount_pitch;
  est.mount_heading = m.mount_heading;
  EXPECT_LT((est.C_w_b() * m.spin_axis_b - Vec3::UnitX()).norm(), 1e-9);
  // Too few spinning samples: not estimated, zero angles.
  const ImuSeries still(imu.begin(), imu.begin() + static_cast<long>(kStatic * kRate));
  const estimation::MountEstimate none = estimation::EstimateMountAngles(still, axle, kStatic, 2.0);
  EXPECT_FALSE(none.valid);
  EXPECT_EQ(none.mount_pitch, 0.0);
  EXPECT_EQ(none.mount_heading, 0.0);
}

}  // namespace
}  // namespace importers
}  // namespace wheelins
