// Tests of the readers and writers of wheelins/core/io.h, the IMU validation
// of imu_checks.h and the geodesy of geodesy.h: round trips, the binary
// layout byte for byte, the committed fixtures, and every bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "wheelins/core/error.h"
#include "wheelins/core/geodesy.h"
#include "wheelins/core/imu_stream.h"
#include "wheelins/core/io.h"
#include "wheelins/core/truth_stream.h"
#include "wheelins/core/output_file.h"

namespace wheelins {
namespace {

const std::string kDataDir = std::string(WHEELINS_TEST_DATA_DIR) + "/core_io";
constexpr double kPiLiteral = 3.141592653589793;
constexpr double kDeg = kPiLiteral / 180.0;

// Fixture imu_small.*: record k has t = 132030 + 0.005 k, gyro = (0.1 k,
// -0.2, 0.3), accel = (0, 0.5 k, -9.75) (tests/data/core_io/README.md).
constexpr int kSmallRecords = 5;
ImuSample SmallRecord(int k) {
  ImuSample s;
  s.t = 132030.0 + 0.005 * k;
  s.gyro = Vec3(0.1 * k, -0.2, 0.3);
  s.accel = Vec3(0.0, 0.5 * k, -9.75);
  return s;
}

class TempDir {
 public:
  TempDir() {
    dir_ = std::filesystem::temp_directory_path() /
           ("wheelins_test_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  }

 private:
  static int counter_;
  std::filesystem::path dir_;
};
int TempDir::counter_ = 0;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Runs f, expects an InputError whose message names `file` and contains
// every string of `parts`.
template <typename F>
void ExpectInputError(F f, const std::string& file, std::vector<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(Contains(msg, file)) << msg;
    for (const auto& p : parts) EXPECT_TRUE(Contains(msg, p)) << "'" << p << "' not in: " << msg;
  }
}

ImuSeries RampSeries(int n, double t0, double dt) {
  ImuSeries s;
  for (int k = 0; k < n; ++k) {
    ImuSample x;
    x.t = t0 + dt * k;
    x.gyro = Vec3(std::sin(0.1 * k), -15.0 + 1e-3 * k, 1e-7 * k);
    x.accel = Vec3(0.01 * k, -9.78 + 1e-4 * k, 3.0 * std::cos(0.2 * k));
    s.push_back(x);
  }
  return s;
}

std::string ImuText(const ImuSeries& s) {
  std::string text;
  char buf[512];
  for (const auto& x : s) {
    std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", x.t, x.gyro.x(),
                  x.gyro.y(), x.gyro.z(), x.accel.x(), x.accel.y(), x.accel.z());
    text += buf;
  }
  return text;
}

ImuSource TextSource(const std::string& path) {
  ImuSource src;
  src.path = path;
  src.format = "text";
  return src;
}

// ---------------------------------------------------------------------------
// Binary IMU
// ---------------------------------------------------------------------------
TEST(ImuBinary, WrittenRecordIsByteExact) {
  TempDir dir;
  ImuSample s;
  s.t = 1.0;
  s.gyro = Vec3(0.5, -2.0, 0.25);
  s.accel = Vec3(0.0, 2.0, -0.5);
  const std::string path = dir.Path("one.bin");
  WriteWheelInsImuBinary(path, {s});
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.size(), 56u);
  // IEEE-754 binary64 bit patterns, little-endian, in the order t, gyro, accel.
  const std::uint64_t kExpected[7] = {0x3FF0000000000000ull, 0x3FE0000000000000ull,
                                      0xC000000000000000ull, 0x3FD0000000000000ull,
                                      0x0000000000000000ull, 0x4000000000000000ull,
                                      0xBFE0000000000000ull};
  for (int f = 0; f < 7; ++f) {
    for (int b = 0; b < 8; ++b) {
      const unsigned expected = static_cast<unsigned>((kExpected[f] >> (8 * b)) & 0xffu);
      EXPECT_EQ(static_cast<unsigned char>(bytes[f * 8 + b]), expected) << "field " << f << " byte " << b;
    }
  }
}

TEST(ImuBinary, ReadsTheCommittedFixture) {
  ImuSource src;
  src.path = kDataDir + "/imu_small.bin";
  const ImuData d = ReadImu(src);
  ASSERT_EQ(d.samples.size(), static_cast<std::size_t>(kSmallRecords));
  for (int k = 0; k < kSmallRecords; ++k) {
    const ImuSample e = SmallRecord(k);
    EXPECT_DOUBLE_EQ(d.samples[k].t, e.t);
    EXPECT_TRUE(d.samples[k].gyro.isApprox(e.gyro, 1e-15) || d.samples[k].gyro == e.gyro);
    EXPECT_EQ(d.samples[k].accel, e.accel);
  }
  EXPECT_DOUBLE_EQ(d.samples[0].dt, 0.0);
  EXPECT_NEAR(d.samples[1].dt, 0.005, 1e-9);
  EXPECT_TRUE(d.gaps.empty());
}

// The original Wheel-INS config fixture drives ReadImu end to end.
TEST(ImuBinary, ReadThroughTheOriginalConfig) {
  const RunConfig cfg = LoadRunConfig(kDataDir + "/wheelins_original_robot.yaml");
  const ImuData d = ReadImu(cfg.imu);
  ASSERT_EQ(d.samples.size(), static_cast<std::size_t>(kSmallRecords));
  EXPECT_DOUBLE_EQ(d.samples.back().t, SmallRecord(kSmallRecords - 1).t);
}

TEST(ImuText, ManyGapsAreAllReported) {
  TempDir dir;
  ImuSeries s = RampSeries(100, 0.0, 0.005);
  for (std::size_t i = 0; i < s.size(); ++i) s[i].t += 0.5 * (i / 4);  // a gap every 4 samples
  const std::string path = dir.Write("gaps.txt", ImuText(s));
  const ImuData d = ReadImu(TextSource(path));
  EXPECT_EQ(d.gaps.size(), 24u);
  for (const ImuGap& g : d.gaps) EXPECT_EQ(g.index % 4, 0u);
}

TEST(ImuBinary, RoundTripIsExact) {
  TempDir dir;
  const ImuSeries s = RampSeries(1000, 353650.005, 0.005);
  const std::string path = dir.Path("imu.bin");
  WriteWheelInsImuBinary(path, s);
  const ImuSeries r = ReadWheelInsImuBinaryRaw(path);
  ASSERT_EQ(r.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(r[i].t, s[i].t);
    EXPECT_EQ(r[i].gyro, s[i].gyro);
    EXPECT_EQ(r[i].accel, s[i].accel);
  }
}

TEST(ImuBinary, TruncatedFinalRecordIsAnError) {
  TempDir dir;
  const std::string path = dir.Path("trunc.bin");
  WriteWheelInsImuBinary(path, RampSeries(2, 0.0, 0.005));
  std::ofstream(path, std::ios::binary | std::ios::app) << std::string(24, '\0');
  ImuSource src;
  src.path = path;
  ExpectInputError([&] { ReadImu(src); }, path, {"record 3", "truncated", "24 of 56"});
}

TEST(ImuFiles, MissingFileIsAnError) {
  ImuSource src;
  src.path = "/nonexistent/imu.bin";
  ExpectInputError([&] { ReadImu(src); }, src.path, {"cannot open"});
  ExpectInputError([&] { ReadOdometer("/nonexistent/odo.txt"); }, "/nonexistent/odo.txt",
                   {"cannot open"});
  ExpectInputError([&] { ReadTruth("/nonexistent/truth.txt"); }, "/nonexistent/truth.txt",
                   {"cannot open"});
}

// ---------------------------------------------------------------------------
// Text IMU
// ---------------------------------------------------------------------------
TEST(ImuText, ReadsFixtureWithHeaderCommentsAndMixedSeparators) {
  const ImuData d = ReadImu(TextSource(kDataDir + "/imu_small.txt"));
  ASSERT_EQ(d.samples.size(), static_cast<std::size_t>(kSmallRecords));
  for (int k = 0; k < kSmallRecords; ++k) {
    const ImuSample e = SmallRecord(k);
    EXPECT_DOUBLE_EQ(d.samples[k].t, e.t);
    EXPECT_TRUE(d.samples[k].gyro.isApprox(e.gyro) || d.samples[k].gyro == e.gyro);
    EXPECT_TRUE(d.samples[k].accel.isApprox(e.accel));
  }
}

TEST(ImuText, WriteReadRoundTripAndAutoFormat) {
  TempDir dir;
  const ImuSeries s = RampSeries(200, 10.0, 0.01);
  const std::string path = dir.Path("imu.txt");
  WriteImuText(path, s);
  ImuSource src;
  src.path = path;  // format auto: text by extension
  const ImuData d = ReadImu(src);
  ASSERT_EQ(d.samples.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(d.samples[i].t, s[i].t);
    EXPECT_EQ(d.samples[i].gyro, s[i].gyro);
    EXPECT_EQ(d.samples[i].accel, s[i].accel);
  }
  EXPECT_EQ(ResolveImuFileFormat(ImuFileFormat::kAuto, "a/b.BIN"), ImuFileFormat::kWheelInsBinary);
  EXPECT_EQ(ResolveImuFileFormat(ImuFileFormat::kAuto, "a/b.csv"), ImuFileFormat::kText);
}

TEST(ImuText, WrongColumnCountNamesTheLine) {
  TempDir dir;
  const std::string path =
      dir.Write("bad.txt", "# t gx gy gz ax ay az\n0 0 0 0 0 0 0\n0.01 0 0 0 0 0\n");
  ExpectInputError([&] { ReadImu(TextSource(path)); }, path,
                   {"line 3", "expected 7 columns, got 6"});
}

TEST(ImuText, FieldThatIsNotANumberNamesLineAndColumn) {
  TempDir dir;
  const std::string path = dir.Write("bad.txt", "0 0 0 0 0 0 0\n0.01 0 0 x1 0 0 0\n");
  ExpectInputError([&] { ReadImu(TextSource(path)); }, path, {"line 2", "column 4", "'x1'"});
}

TEST(ImuText, NanOrInfIsAnErrorByDefault) {
  TempDir dir;
  const std::string nan_path = dir.Write("nan.txt", "0 0 0 0 0 0 0\n0.01 0 nan 0 0 0 0\n");
  ExpectInputError([&] { ReadImu(TextSource(nan_path)); }, nan_path,
                   {"line 2", "gyro y", "nan"});
  const std::string inf_path = dir.Write("inf.txt", "0 0 0 0 0 0 0\n0.01 0 0 0 0 0 -inf\n");
  ExpectInputError([&] { ReadImu(TextSource(inf_path)); }, inf_path,
                   {"line 2", "accel z", "inf"});
}

TEST(ImuBinary, NanIsAnErrorNamingTheRecord) {
  TempDir dir;
  ImuSeries s = RampSeries(4, 0.0, 0.005);
  s[2].accel.y() = std::numeric_limits<double>::quiet_NaN();
  const std::string path = dir.Path("nan.bin");
  WriteWheelInsImuBinary(path, s);
  ImuSource src;
  src.path = path;
  ExpectInputError([&] { ReadImu(src); }, path, {"record 3", "accel y"});
}

TEST(ImuText, NonFiniteRowsCanBeDroppedWithACount) {
  TempDir dir;
  ImuSeries s = RampSeries(10, 0.0, 0.005);
  std::string text = ImuText(s);
  // Replace the gyro x of rows 4 and 7 (1-based lines) by nan and inf.
  std::vector<std::string> lines;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t e = text.find('\n', pos);
    lines.push_back(text.substr(pos, e - pos));
    pos = e + 1;
  }
  auto poison = [&](int line, const char* value) {
    std::string& l = lines[line - 1];
    const std::size_t a = l.find(' ');
    const std::size_t b = l.find(' ', a + 1);
    l = l.substr(0, a + 1) + value + l.substr(b);
  };
  poison(4, "nan");
  poison(7, "inf");
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  const std::string path = dir.Write("nan.txt", out);
  ImuSource src = TextSource(path);
  src.drop_non_finite = true;
  const ImuData d = ReadImu(src);
  EXPECT_EQ(d.dropped_non_finite, 2u);
  ASSERT_EQ(d.samples.size(), 8u);
  for (const auto& x : d.samples) EXPECT_TRUE(x.gyro.allFinite());
  EXPECT_DOUBLE_EQ(d.samples[3].t, s[4].t);  // row 4 (index 3) dropped
  EXPECT_NEAR(d.samples[3].dt, 2 * 0.005, 1e-12);
}

TEST(ImuText, TimestampGoingBackwardsIsAnError) {
  TempDir dir;
  const std::string path =
      dir.Write("back.txt", "0 0 0 0 0 0 0\n0.01 0 0 0 0 0 0\n0.005 0 0 0 0 0 0\n");
  ExpectInputError([&] { ReadImu(TextSource(path)); }, path,
                   {"line 3", "goes backwards", "0.005", "line 2"});
}

TEST(ImuBinary, RepeatedTimestampIsAnError) {
  TempDir dir;
  ImuSeries s = RampSeries(5, 100.0, 0.005);
  s[3].t = s[2].t;
  const std::string path = dir.Path("rep.bin");
  WriteWheelInsImuBinary(path, s);
  ImuSource src;
  src.path = path;
  ExpectInputError([&] { ReadImu(src); }, path, {"record 4", "repeats", "record 3"});
}

TEST(ImuText, GapIsKeptReportedAndMarked) {
  TempDir dir;
  ImuSeries s = RampSeries(20, 0.0, 0.005);
  for (std::size_t i = 12; i < s.size(); ++i) s[i].t += 1.5;  // 1.5 s hole before index 12
  const std::string path = dir.Write("gap.txt", ImuText(s));
  ImuSource src = TextSource(path);
  src.max_gap = 0.1;
  const ImuData d = ReadImu(src);
  ASSERT_EQ(d.samples.size(), s.size());  // nothing dropped
  ASSERT_EQ(d.gaps.size(), 1u);
  EXPECT_EQ(d.gaps[0].index, 12u);
  EXPECT_NEAR(d.gaps[0].length(), 1.505, 1e-9);
  EXPECT_DOUBLE_EQ(d.gaps[0].t_begin, s[11].t);
  EXPECT_DOUBLE_EQ(d.gaps[0].t_end, s[12].t);
  EXPECT_NEAR(d.samples[12].dt, 1.505, 1e-9);
  EXPECT_TRUE(d.AfterGap(12));
  EXPECT_FALSE(d.AfterGap(11));
  EXPECT_FALSE(d.AfterGap(13));
  // A longer limit: no gap.
  src.max_gap = 2.0;
  EXPECT_TRUE(ReadImu(src).gaps.empty());
}

TEST(ImuText, TimeOffsetAndStartEndSelection) {
  TempDir dir;
  const ImuSeries s = RampSeries(100, 0.0, 0.01);  // t = 0 .. 0.99
  const std::string path = dir.Write("sel.txt", ImuText(s));
  ImuSource src = TextSource(path);
  src.time_offset = 10.0;
  src.start_time = 10.2;
  src.end_time = 10.5;
  const ImuData d = ReadImu(src);
  ASSERT_FALSE(d.samples.empty());
  EXPECT_NEAR(d.samples.front().t, 10.2, 1e-9);
  EXPECT_NEAR(d.samples.back().t, 10.5, 1e-9);
  EXPECT_EQ(d.samples.size(), 31u);
  // The first kept sample's interval is known from the record before it.
  EXPECT_NEAR(d.samples.front().dt, 0.01, 1e-9);
  EXPECT_EQ(d.samples.front().gyro, s[20].gyro);
  // end_time < 0: to the end.
  src.end_time = -1.0;
  EXPECT_EQ(ReadImu(src).samples.size(), 80u);
  // Empty selection.
  src.start_time = 50.0;
  ExpectInputError([&] { ReadImu(src); }, path, {"no IMU samples", "start_time"});
}

TEST(ImuText, IncrementsAreConvertedToRates) {
  TempDir dir;
  constexpr double kDt = 0.005;
  ImuSeries inc;
  for (int k = 0; k < 10; ++k) {
    ImuSample x;
    x.t = kDt * k;
    x.gyro = Vec3(-15.0, 0.1 * k, 0.0) * kDt;   // rad
    x.accel = Vec3(0.0, 0.2, -9.8) * kDt;        // m/s
    inc.push_back(x);
  }
  const std::string path = dir.Write("inc.txt", ImuText(inc));
  ImuSource src = TextSource(path);
  src.increments = true;
  src.rate = 1.0 / kDt;
  const ImuData d = ReadImu(src);
  ASSERT_EQ(d.samples.size(), inc.size());
  for (std::size_t k = 0; k < d.samples.size(); ++k) {
    EXPECT_NEAR(d.samples[k].gyro.x(), -15.0, 1e-9);
    EXPECT_NEAR(d.samples[k].gyro.y(), 0.1 * k, 1e-9);
    EXPECT_NEAR(d.samples[k].accel.z(), -9.8, 1e-9);
    EXPECT_NEAR(d.samples[k].dt, kDt, 1e-12);
  }
  // Without a nominal rate the first increment has no interval: removed.
  src.rate = 0.0;
  const ImuData d2 = ReadImu(src);
  EXPECT_EQ(d2.samples.size(), inc.size() - 1);
  EXPECT_NEAR(d2.samples.front().gyro.x(), -15.0, 1e-9);
}

TEST(ImuChecks, ValidateImuIsReusableByOtherReaders) {
  ImuSeries s = RampSeries(6, 0.0, 0.01);
  RecordLocator where;
  where.kind = "line";
  where.numbers = {3, 4, 5, 6, 7, 8};  // e.g. a CSV with two header lines
  s[4].t = s[3].t;
  ExpectInputError([&] { ValidateImu("dot.csv", s, {}, where); }, "dot.csv",
                   {"line 7", "repeats", "line 6"});
  s = RampSeries(6, 0.0, 0.01);
  s[1].gyro.z() = std::numeric_limits<double>::infinity();
  ImuCheckOptions opt;
  opt.non_finite = NonFinitePolicy::kDrop;
  const ImuData d = ValidateImu("dot.csv", s, opt, where);
  EXPECT_EQ(d.dropped_non_finite, 1u);
  EXPECT_EQ(d.samples.size(), 5u);
  EXPECT_EQ(where.numbers.size(), 6u);  // the caller's locator is not touched
}

// ---------------------------------------------------------------------------
// Odometer
// ---------------------------------------------------------------------------
TEST(Odometer, BinaryAndTextRoundTrips) {
  TempDir dir;
  OdoSeries odo;
  for (int k = 0; k < 50; ++k) odo.push_back({132030.005 + 0.5 * k, 1.39 + 0.01 * std::sin(k)});
  for (const char* name : {"odo.bin", "odo.txt"}) {
    const std::string path = dir.Path(name);
    WriteOdometer(path, odo);
    const OdoSeries r = ReadOdometer(path);
    ASSERT_EQ(r.size(), odo.size()) << name;
    for (std::size_t i = 0; i < odo.size(); ++i) {
      EXPECT_EQ(r[i].t, odo[i].t) << name;
      EXPECT_EQ(r[i].speed, odo[i].speed) << name;
    }
  }
  EXPECT_EQ(std::filesystem::file_size(dir.Path("odo.bin")), odo.size() * 16u);
}

TEST(Odometer, BadInputs) {
  TempDir dir;
  const std::string cols = dir.Write("cols.txt", "0 1\n0.5 1 2\n");
  ExpectInputError([&] { ReadOdometer(cols); }, cols, {"line 2", "expected 2 columns"});
  const std::string nan = dir.Write("nan.txt", "0 1\n0.5 nan\n");
  ExpectInputError([&] { ReadOdometer(nan); }, nan, {"line 2", "speed"});
  const std::string back = dir.Write("back.txt", "1 1\n0.5 1\n");
  ExpectInputError([&] { ReadOdometer(back); }, back, {"line 2", "backwards"});
  const std::string trunc = dir.Write("trunc.bin", std::string(16 * 3 + 8, '\0'));
  ExpectInputError([&] { ReadOdometer(trunc); }, trunc, {"record 4", "truncated"});
}

// The real odometer record of the Wheel-INS robot test (shared data, read
// only; skipped when absent).
TEST(Odometer, ReadsTheSharedWheelInsOdoBin) {
  const std::string path = "/work/shared/data/wheelins-tracks/robot/odo.bin";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  const OdoSeries odo = ReadOdometer(path);
  ASSERT_EQ(odo.size(), 1830u);  // README of the shared data
  EXPECT_NEAR(odo.front().t, 132030.005, 1e-6);
  double max_speed = 0.0;
  for (const auto& o : odo) max_speed = std::max(max_speed, o.speed);
  EXPECT_NEAR(max_speed, 1.88, 0.01);
}

// ---------------------------------------------------------------------------
// Truth
// ---------------------------------------------------------------------------
// 30 records of a made-up truth with every field set.
TruthSeries SampleTruth() {
  TruthSeries truth;
  for (int k = 0; k < 30; ++k) {
    TruthRecord r;
    r.t = 1000.0 + 0.01 * k;
    r.p_wheel_n = Vec3(1.5 * k, -0.25 * k, 0.01 * std::sin(k));
    r.v_wheel_n = Vec3(1.5, -0.25, 0.003 * k);
    r.rpy_vehicle = Vec3(0.01, -0.02, WrapPi(0.3 * k));
    r.rpy_imu = Vec3(WrapPi(2.0 * k), 0.05, WrapPi(0.3 * k + kPiLiteral / 2));
    r.p_imu_n = r.p_wheel_n + Vec3(0.01, 0.02, -0.03);
    r.distance = 1.52 * k;
    truth.push_back(r);
  }
  return truth;
}

TEST(Truth, RoundTrip) {
  TempDir dir;
  const TruthSeries truth = SampleTruth();
  const std::string path = dir.Path("truth.txt");
  WriteTruth(path, truth);
  const TruthSeries r = ReadTruthFile(path);
  ASSERT_EQ(r.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(r[i].t, truth[i].t, 1e-9);
    EXPECT_LT((r[i].p_wheel_n - truth[i].p_wheel_n).norm(), 1e-8);
    EXPECT_LT((r[i].v_wheel_n - truth[i].v_wheel_n).norm(), 1e-8);
    EXPECT_LT((r[i].rpy_vehicle - truth[i].rpy_vehicle).norm(), 1e-9);
    EXPECT_LT((r[i].rpy_imu - truth[i].rpy_imu).norm(), 1e-9);
    EXPECT_LT((r[i].p_imu_n - truth[i].p_imu_n).norm(), 1e-8);
    EXPECT_NEAR(r[i].distance, truth[i].distance, 1e-9);
  }
}

// TruthStream yields ReadTruth's records one at a time, reports the line
// of each, and finds a later error only when it gets there (memory does not
// hold the file).
TEST(Truth, StreamYieldsTheRecordsOfReadTruth) {
  TempDir dir;
  const TruthSeries truth = SampleTruth();
  const std::string path = dir.Path("truth.txt");
  WriteTruth(path, truth);
  const TruthSeries whole = ReadTruth(path);
  TruthStream stream(path);
  TruthRecord r;
  std::size_t n = 0;
  while (stream.Next(&r)) {
    ASSERT_LT(n, whole.size());
    EXPECT_EQ(r.t, whole[n].t);
    EXPECT_EQ(r.p_wheel_n, whole[n].p_wheel_n);
    EXPECT_EQ(r.distance, whole[n].distance);
    EXPECT_EQ(stream.line(), n + 3);  // after the magic and the column line
    ++n;
  }
  EXPECT_EQ(n, whole.size());
  EXPECT_EQ(stream.records(), whole.size());

  const std::string header = "# wheelins-truth v1\n# columns\n";
  const std::string row0 = "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  const std::string row1 = "1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  const std::string back = dir.Write("back.txt", header + row0 + row1 + row0);
  TruthStream late(back);
  EXPECT_TRUE(late.Next(&r));
  EXPECT_TRUE(late.Next(&r));
  ExpectInputError([&] { late.Next(&r); }, back, {"line 5", "goes backwards", "line 4"});
  const std::string other = dir.Write("other.txt", "0 1 2 3\n");
  ExpectInputError([&] { TruthStream s(other); }, other, {"line 1", "wheelins-truth"});
}

TEST(Truth, BadInputs) {
  TempDir dir;
  const std::string other = dir.Write("other.txt", "0 1 2 3\n");
  ExpectInputError([&] { ReadTruth(other); }, other, {"line 1", "wheelins-truth"});
  const std::string header = "# wheelins-truth v1\n# columns\n";
  const std::string row = "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  const std::string cols = dir.Write("cols.txt", header + row + "1 0 0\n");
  ExpectInputError([&] { ReadTruth(cols); }, cols, {"line 4", "expected 17 columns, got 3"});
  const std::string nan =
      dir.Write("nan.txt", header + row + "1 0 nan 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
  ExpectInputError([&] { ReadTruth(nan); }, nan, {"line 4", "p_wheel_n.y"});
  const std::string rep = dir.Write("rep.txt", header + row + row);
  ExpectInputError([&] { ReadTruth(rep); }, rep, {"line 4", "repeats"});
}

// ---------------------------------------------------------------------------
// Geodesy and the i2Nav .nav reference
// ---------------------------------------------------------------------------
TEST(Geodesy, KnownPointsAndRoundTrip) {
  constexpr double kA = 6378137.0;  // WGS-84 semi-major axis
  constexpr double kE2 = 6.69437999014e-3;
  const Vec3 x0 = GeodeticToEcef({0.0, 0.0, 0.0});
  EXPECT_NEAR(x0.x(), kA, 1e-6);
  EXPECT_NEAR(x0.norm(), kA, 1e-6);
  const Vec3 pole = GeodeticToEcef({kPiLiteral / 2, 0.0, 100.0});
  EXPECT_NEAR(pole.z(), kA * std::sqrt(1.0 - kE2) + 100.0, 1e-6);
  EXPECT_NEAR(std::hypot(pole.x(), pole.y()), 0.0, 1e-6);
  for (double lat_deg : {-80.0, -30.0, 0.0, 30.5, 60.0, 89.0}) {
    const Geodetic g{lat_deg * kDeg, 114.3 * kDeg, 45.0};
    const Geodetic back = EcefToGeodetic(GeodeticToEcef(g));
    EXPECT_NEAR(back.lat, g.lat, 1e-11) << lat_deg;
    EXPECT_NEAR(back.lon, g.lon, 1e-12) << lat_deg;
    EXPECT_NEAR(back.h, g.h, 1e-6) << lat_deg;
  }
}

TEST(Geodesy, LocalNedMatchesCurvatureRadii) {
  constexpr double kA = 6378137.0;
  constexpr double kE2 = 6.69437999014e-3;
  const double lat0 = 30.5 * kDeg;
  const Geodetic o{lat0, 114.3 * kDeg, 20.0};
  const LocalNed ned(o);
  const double s2 = std::sin(lat0) * std::sin(lat0);
  const double M = kA * (1 - kE2) / std::pow(1 - kE2 * s2, 1.5);  // meridian radius
  const double N = kA / std::sqrt(1 - kE2 * s2);                  // prime vertical
  const double dlat = 1e-6, dlon = 2e-6;  // about 6 m and 11 m
  const Vec3 p = ned.ToNed({lat0 + dlat, o.lon + dlon, o.h + 3.0});
  EXPECT_NEAR(p.x(), (M + o.h) * dlat, 1e-3);
  EXPECT_NEAR(p.y(), (N + o.h) * std::cos(lat0) * dlon, 1e-3);
  EXPECT_NEAR(p.z(), -3.0, 1e-3);
  const Geodetic back = ned.FromNed(p);
  EXPECT_NEAR(back.lat, lat0 + dlat, 1e-12);
  EXPECT_NEAR(back.h, o.h + 3.0, 1e-6);
}

TEST(I2NavReference, ConvertsToLocalNedAboutTheFirstRecord) {
  TempDir dir;
  const double lat0 = 30.52, lon0 = 114.35, h0 = 25.0;
  std::string text = "# week sow lat lon h vn ve vd roll pitch yaw\n";
  char buf[512];
  // Three epochs moving north-east, the last one across a week rollover.
  const double sows[3] = {604799.0, 604799.5, 0.0};
  const int weeks[3] = {2200, 2200, 2201};
  for (int k = 0; k < 3; ++k) {
    std::snprintf(buf, sizeof(buf), "%d %.3f %.12f %.12f %.4f 1.0 0.5 -0.01 0.5 -1.0 %.3f\n",
                  weeks[k], sows[k], lat0 + 1e-5 * k, lon0 + 2e-5 * k, h0 + 0.1 * k, 350.0 + k);
    text += buf;
  }
  const std::string path = dir.Write("ref.nav", text);
  const NavReference ref = ReadI2NavReference(path);
  ASSERT_EQ(ref.records.size(), 3u);
  EXPECT_NEAR(ref.origin.lat, lat0 * kDeg, 1e-15);
  EXPECT_TRUE(ref.records[0].p_wheel_n.isZero(1e-9));
  EXPECT_NEAR(ref.records[1].t - ref.records[0].t, 0.5, 1e-9);
  EXPECT_NEAR(ref.records[2].t - ref.records[0].t, 1.0, 1e-9);  // week rollover
  const LocalNed ned({lat0 * kDeg, lon0 * kDeg, h0});
  const Vec3 expect2 = ned.ToNed({(lat0 + 2e-5) * kDeg, (lon0 + 4e-5) * kDeg, h0 + 0.2});
  EXPECT_LT((ref.records[2].p_wheel_n - expect2).norm(), 1e-6);
  EXPECT_GT(ref.records[2].p_wheel_n.x(), 2.0);   // north: 2e-5 deg, about 2.2 m
  EXPECT_GT(ref.records[2].p_wheel_n.y(), 3.5);   // east: 4e-5 deg, about 3.8 m
  EXPECT_NEAR(ref.records[2].p_wheel_n.z(), -0.2, 1e-3);
  EXPECT_TRUE(ref.records[1].v_wheel_n.isApprox(Vec3(1.0, 0.5, -0.01)));
  EXPECT_NEAR(ref.records[1].rpy_vehicle.z(), 351.0 * kDeg, 1e-12);
  const double d01 = (ref.records[1].p_wheel_n - ref.records[0].p_wheel_n).norm();
  const double d12 = (ref.records[2].p_wheel_n - ref.records[1].p_wheel_n).norm();
  EXPECT_NEAR(ref.records[2].distance, d01 + d12, 1e-9);
  EXPECT_TRUE(std::isnan(ref.records[1].rpy_imu.x()));
  EXPECT_TRUE(std::isnan(ref.records[1].p_imu_n.x()));
  // The extension rule of truth paths.
  const TruthSeries by_ext = ReadTruthFile(path);
  ASSERT_EQ(by_ext.size(), 3u);
  EXPECT_LT((by_ext[2].p_wheel_n - ref.records[2].p_wheel_n).norm(), 1e-12);
  const std::string bad = dir.Write("bad.nav", "2200 1 30 114 20 0 0 0 0 0\n");
  ExpectInputError([&] { ReadI2NavReference(bad); }, bad, {"line 1", "expected 11 columns"});
}

// ---------------------------------------------------------------------------
// Trajectories
// ---------------------------------------------------------------------------
Trajectory SomeTrajectory(int n) {
  Trajectory traj;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < n; ++k) {
    TrajectoryPoint p;
    p.t = 132030.005 + 0.005 * k;
    p.p_n = Vec3(100.0 * u(rng), 100.0 * u(rng), u(rng));
    p.v_n = Vec3(2.0 * u(rng), 2.0 * u(rng), 0.1 * u(rng));
    p.q_n_x = QuatFromEuler(Vec3(kPiLiteral * u(rng), 1.5 * u(rng), kPiLiteral * u(rng)));
    traj.push_back(p);
  }
  return traj;
}

double AngleBetween(const Quat& a, const Quat& b) { return a.angularDistance(b); }

TEST(Trajectory, WheelInsTrajRoundTrip) {
  TempDir dir;
  const Trajectory traj = SomeTrajectory(300);
  const std::string path = dir.Path("traj.txt");
  WriteTrajectory(path, traj, TrajectoryFormat::kWheelInsTraj);
  const Trajectory r = ReadTrajectory(path, TrajectoryFormat::kWheelInsTraj);
  ASSERT_EQ(r.size(), traj.size());
  for (std::size_t i = 0; i < traj.size(); ++i) {
    EXPECT_NEAR(r[i].t, traj[i].t, 1e-9);
    EXPECT_LT((r[i].p_n - traj[i].p_n).cwiseAbs().maxCoeff(), 5.1e-7);
    EXPECT_LT((r[i].v_n - traj[i].v_n).cwiseAbs().maxCoeff(), 5.1e-7);
    EXPECT_LT(AngleBetween(r[i].q_n_x, traj[i].q_n_x), 1e-9);
  }
}

TEST(Trajectory, TumRoundTripAndColumns) {
  TempDir dir;
  const Trajectory traj = SomeTrajectory(300);
  const std::string path = dir.Path("traj.tum");
  WriteTrajectory(path, traj, TrajectoryFormat::kTum);
  const Trajectory r = ReadTrajectory(path, TrajectoryFormat::kTum);
  ASSERT_EQ(r.size(), traj.size());
  for (std::size_t i = 0; i < traj.size(); ++i) {
    EXPECT_NEAR(r[i].t, traj[i].t, 1e-9);
    EXPECT_LT((r[i].p_n - traj[i].p_n).cwiseAbs().maxCoeff(), 5.1e-7);
    EXPECT_LT(AngleBetween(r[i].q_n_x, traj[i].q_n_x), 1e-8);
    EXPECT_TRUE(std::isnan(r[i].v_n.x()));  // TUM has no velocity
  }
  // Column order t x y z qx qy qz qw: check one line against the values.
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  EXPECT_EQ(line[0], '#');
  std::getline(in, line);
  double v[8];
  ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf %lf %lf %lf %lf %lf", &v[0], &v[1], &v[2],
                        &v[3], &v[4], &v[5], &v[6], &v[7]),
            8);
  const Quat q = traj[0].q_n_x.normalized();
  EXPECT_NEAR(v[1], traj[0].p_n.x(), 1e-6);
  EXPECT_NEAR(v[4], q.x(), 1e-9);
  EXPECT_NEAR(v[7], q.w(), 1e-9);
}

TEST(Trajectory, StreamingWriterFromNavStates) {
  TempDir dir;
  const std::string path = dir.Path("nav.txt");
  {
    TrajectoryWriter w(path, TrajectoryFormat::kWheelInsTraj);
    for (int k = 0; k < 5000; ++k) {
      NavState s;
      s.t = 0.005 * k;
      s.p_n = Vec3(k, -k, 0.5);
      s.v_n = Vec3(1.0, 2.0, 3.0);
      s.q_n_b = QuatFromEuler(Vec3(0.1, -0.2, 3.0));
      w.Write(s);
    }
    EXPECT_EQ(w.rows(), 5000u);
  }  // closed by the destructor
  const Trajectory r = ReadTrajectory(path, TrajectoryFormat::kWheelInsTraj);
  ASSERT_EQ(r.size(), 5000u);
  EXPECT_NEAR(r[4999].p_n.x(), 4999.0, 1e-9);
  EXPECT_TRUE(EulerFromQuat(r[10].q_n_x).isApprox(Vec3(0.1, -0.2, 3.0), 1e-9));
}

TEST(Trajectory, BadInputs) {
  TempDir dir;
  const std::string cols = dir.Write("cols.txt", "0 0 0 0 0 0 0 0 0 0\n1 0 0 0\n");
  ExpectInputError([&] { ReadTrajectory(cols, TrajectoryFormat::kWheelInsTraj); }, cols,
                   {"line 2", "expected 10 columns, got 4"});
  const std::string quat = dir.Write("q.tum", "0 0 0 0 0 0 0 2\n");
  ExpectInputError([&] { ReadTrajectory(quat, TrajectoryFormat::kTum); }, quat,
                   {"line 1", "not unit"});
  const std::string back = dir.Write("b.tum", "1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  ExpectInputError([&] { ReadTrajectory(back, TrajectoryFormat::kTum); }, back,
                   {"line 2", "backwards"});
  ExpectInputError([] { TrajectoryWriter w("/nonexistent/dir/t.txt", TrajectoryFormat::kTum); },
                   "/nonexistent/dir/t.txt", {"cannot open for writing"});
}

TEST(AppendFixed, MatchesPrintfRounding) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-8, 8);
  char fast[64], ref[64];
  int mismatches = 0;
  constexpr int kTrials = 20000;
  for (int i = 0; i < kTrials; ++i) {
    const double x = mant(rng) * std::pow(10.0, expo(rng));
    for (int d : {0, 3, 6, 9}) {
      *AppendFixed(fast, x, d) = '\0';
      std::snprintf(ref, sizeof(ref), "%.*f", d, x);
      if (std::strcmp(fast, ref) != 0) {
        // Only near-ties may differ, by one unit in the last printed digit
        // (plus the double spacing of the parsed values), and "-0.000" vs
        // "0.000".
        ++mismatches;
        EXPECT_NEAR(std::strtod(fast, nullptr), std::strtod(ref, nullptr),
                    1.5 * std::pow(10.0, -d) + 1e-15 * std::abs(x))
            << x << " " << fast << " " << ref;
      }
    }
  }
  EXPECT_LT(mismatches, kTrials / 100);
  std::printf("AppendFixed: %d of %d strings differ from printf in the last digit\n", mismatches, 4 * kTrials);
  *AppendFixed(fast, -0.5, 6) = '\0';
  EXPECT_STREQ(fast, "-0.500000");
  *AppendFixed(fast, 132030.005, 9) = '\0';
  EXPECT_STREQ(fast, "132030.005000000");
  *AppendFixed(fast, 3e12, 2) = '\0';  // beyond the fast path
  EXPECT_STREQ(fast, "3000000000000.00");
  *AppendFixed(fast, std::numeric_limits<double>::quiet_NaN(), 3) = '\0';
  EXPECT_STREQ(fast, "nan");
}

// Issue 13: AppendFixed advanced by what snprintf would have written (up to
// 316 characters) into a 64-character promise. Every finite double now fits
// kMaxFixedChars and matches printf exactly beyond the fast path.
TEST(AppendFixed, AnyFiniteDoubleFitsTheBoundAndMatchesPrintf) {
  const double max = std::numeric_limits<double>::max();
  const double denorm = std::numeric_limits<double>::denorm_min();
  const double values[] = {1e50, -1e50, 1e300, 5.69e307, max, -max, -0.0, 0.0,
                           denorm, -denorm, std::numeric_limits<double>::min(), 9.0e15, 2.5e-7};
  constexpr std::size_t kGuard = 64;
  std::vector<char> buffer(kMaxFixedChars + kGuard);
  std::vector<char> ref(kMaxFixedChars + kGuard);
  for (const double x : values) {
    for (const int d : {0, 6, 9, kMaxFixedDecimals, kMaxFixedDecimals + 5}) {
      std::fill(buffer.begin(), buffer.end(), 'Z');
      const char* end = AppendFixed(buffer.data(), x, d);
      const std::size_t n = static_cast<std::size_t>(end - buffer.data());
      EXPECT_LE(n, kMaxFixedChars) << x << " " << d;
      for (std::size_t i = n; i < buffer.size(); ++i) ASSERT_EQ(buffer[i], 'Z') << x << " " << d;
      const int printed = std::snprintf(ref.data(), ref.size(), "%.*f",
                                        std::min(d, kMaxFixedDecimals), x);
      ASSERT_GT(printed, 0);
      EXPECT_EQ(std::string(buffer.data(), n), std::string(ref.data(), static_cast<std::size_t>(printed)))
          << x << " " << d;
      EXPECT_EQ(std::memchr(buffer.data(), '\0', n), nullptr);
    }
  }
  // -0.0 and denormals keep printf's sign.
  char small[kMaxFixedChars];
  *AppendFixed(small, -0.0, 6) = '\0';
  EXPECT_STREQ(small, "-0.000000");
  *AppendFixed(small, denorm, 9) = '\0';
  EXPECT_STREQ(small, "0.000000000");
}

// Huge positions through the streaming writer (several buffer flushes):
// no NUL bytes, every row read back exactly.
TEST(Trajectory, HugeValuesThroughTheWriterReadBackExactly) {
  TempDir dir;
  const std::string path = dir.Path("huge.txt");
  const double max = std::numeric_limits<double>::max();
  const double denorm = std::numeric_limits<double>::denorm_min();
  constexpr int kRows = 5000;  // ~1 kB a row: more than one 4 MiB buffer
  {
    TrajectoryWriter w(path, TrajectoryFormat::kWheelInsTraj);
    for (int k = 0; k < kRows; ++k) {
      TrajectoryPoint p;
      p.t = k;
      p.p_n = Vec3(1e50, 1e300, 5.69e307);
      p.v_n = Vec3(-0.0, denorm, -max);
      w.Write(p);
    }
    w.Close();
  }
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find('\0'), std::string::npos);
  const Trajectory r = ReadTrajectory(path, TrajectoryFormat::kWheelInsTraj);
  ASSERT_EQ(r.size(), static_cast<std::size_t>(kRows));
  for (const TrajectoryPoint& p : r) {
    EXPECT_EQ(p.p_n, Vec3(1e50, 1e300, 5.69e307));
    EXPECT_EQ(p.v_n.z(), -max);
    EXPECT_EQ(p.v_n.x(), 0.0);
  }
}

// Writes onto a full disk fail, naming the file and the reason.
TEST(OutputFile, FullDiskIsAnErrorNamingTheFile) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  ExpectInputError([] { WriteTextFile("/dev/full", "summary\n"); }, "/dev/full",
                   {"No space left on device"});
  ExpectInputError(
      [] {
        TrajectoryWriter w("/dev/full", TrajectoryFormat::kTum);
        TrajectoryPoint p;
        w.Write(p);
        w.Close();
      },
      "/dev/full", {"No space left on device"});
  ExpectInputError([] { WriteImuText("/dev/full", RampSeries(10, 0.0, 0.01)); }, "/dev/full",
                   {"write failed", "No space left on device"});
}

// A second lock on one folder (another run) is refused, naming the folder.
TEST(OutputFile, OutputFolderLockIsExclusive) {
  TempDir dir;
  const std::string out = dir.Path("out");
  {
    const OutputFolderLock first(out);
    ExpectInputError([&] { OutputFolderLock second(out); }, out,
                     {"in use by another run", std::to_string(::getpid())});
  }
  EXPECT_NO_THROW(OutputFolderLock again(out));
}

// Impossible IMU values (beyond any sensor's range) are errors naming the
// record, or dropped with the non-finite records under non_finite: drop.
TEST(ImuChecks, ImpossibleValuesAreErrorsOrDropped) {
  TempDir dir;
  ImuSeries s = RampSeries(50, 100.0, 0.01);
  s[10].gyro.y() = 1e10;                        // rad/s
  s[20].accel.z() = -2.0 * kMaxPlausibleAccel;  // m/s^2
  const std::string path = dir.Path("imu.bin");
  WriteWheelInsImuBinary(path, s);
  ImuSource src;
  src.path = path;
  ExpectInputError([&] { ReadImu(src); }, path, {"record 11", "impossible value", "gyro y"});
  src.drop_non_finite = true;
  const ImuData d = ReadImu(src);
  EXPECT_EQ(d.dropped_non_finite, 2u);
  EXPECT_EQ(d.samples.size(), 48u);
  // The limits themselves pass; increments are checked per nominal interval.
  s = RampSeries(50, 100.0, 0.01);
  s[10].gyro.x() = kMaxPlausibleGyro;
  s[11].accel.x() = -kMaxPlausibleAccel;
  WriteWheelInsImuBinary(path, s);
  src.drop_non_finite = false;
  EXPECT_EQ(ReadImu(src).samples.size(), 50u);
  src.increments = true;
  src.rate = 100.0;
  ExpectInputError([&] { ReadImu(src); }, path, {"record 11", "impossible value", "gyro x"});
}

// A folder where a file is read names the folder (it was an uncaught
// std::length_error).
TEST(ImuReaders, FolderIsAnError) {
  TempDir dir;
  const std::string folder = dir.Path("sub");
  std::filesystem::create_directories(folder);
  ImuSource src;
  src.path = folder;
  ExpectInputError([&] { ReadImu(src); }, folder, {"is a folder"});
  ExpectInputError([&] { ReadTruth(folder); }, folder, {"is a folder"});
  ExpectInputError([&] { ReadOdometer(folder); }, folder, {"is a folder"});
  ExpectInputError([&] { ReadTrajectory(folder, TrajectoryFormat::kTum); }, folder, {"is a folder"});
}

// The streaming reader yields what ReadImu returns (ReadImu collects it),
// gaps flagged on the sample after them, with a start-time cut.
TEST(ImuStream, YieldsTheSamplesOfReadImuOneByOne) {
  TempDir dir;
  ImuSeries s = RampSeries(3000, 10.0, 0.005);
  for (std::size_t i = 1500; i < s.size(); ++i) s[i].t += 0.7;  // one gap
  const std::string path = dir.Path("stream.bin");
  WriteWheelInsImuBinary(path, s);
  ImuSource src;
  src.path = path;
  src.start_time = 10.5;
  const ImuData all = ReadImu(src);
  ImuStream stream(src);
  ImuSample x;
  bool after_gap = false;
  std::size_t i = 0;
  while (stream.Next(&x, &after_gap)) {
    ASSERT_LT(i, all.samples.size());
    EXPECT_EQ(x.t, all.samples[i].t);
    EXPECT_EQ(x.dt, all.samples[i].dt);
    EXPECT_EQ(x.gyro, all.samples[i].gyro);
    EXPECT_EQ(after_gap, all.AfterGap(i));
    ++i;
  }
  EXPECT_EQ(i, all.samples.size());
  EXPECT_EQ(stream.samples(), i);
  ASSERT_EQ(all.gaps.size(), 1u);
  EXPECT_EQ(all.samples[all.gaps[0].index].t, s[1500].t);
  EXPECT_NEAR(all.samples.front().dt, 0.005, 1e-12);  // the record before the cut
}

}  // namespace
}  // namespace wheelins
