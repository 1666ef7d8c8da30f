// The KF-GINS / OB_GINS GNSS file (wheelins/core/gnss_io.h): both layouts
// and separators as those programs accept them, comments, the round trip of
// WriteGnssFile, every bad input (named by file, line and column) and the
// span check.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "support/test_temp_path.h"
#include "wheelins/core/error.h"
#include "wheelins/core/gnss_io.h"

namespace wheelins {
namespace {

constexpr double kPiLiteral = 3.141592653589793;
constexpr double kDeg = kPiLiteral / 180.0;

std::string WriteText(const std::string& name, const std::string& text) {
  const std::string path = test::TestTempPath(name);
  std::ofstream(path) << text;
  return path;
}

// The InputError message of reading `text`, or "" when it reads.
std::string ReadError(const std::string& text) {
  const std::string path = WriteText("bad.txt", text);
  try {
    ReadGnssFile(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    return e.what();
  }
  return "";
}

const std::string kGood1 = "100.0 30.5 114.3 20.0 0.02 0.02 0.04\n";
const std::string kGood2 = "100.2 30.5000001 114.3000002 20.1 0.02 0.03 0.05\n";

TEST(GnssFile, ReadsTheSevenColumnLayout) {
  const std::string path = WriteText("gnss.txt", "# t lat lon h sn se sd\n\n" + kGood1 + kGood2);
  const std::vector<GnssFix> f = ReadGnssFile(path);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].t, 100.0);
  EXPECT_NEAR(f[0].position.lat, 30.5 * kDeg, 1e-15);
  EXPECT_NEAR(f[0].position.lon, 114.3 * kDeg, 1e-15);
  EXPECT_EQ(f[0].position.h, 20.0);
  EXPECT_EQ(f[1].std_ned, Vec3(0.02, 0.03, 0.05));
}

TEST(GnssFile, AcceptsWhatKfGinsSplitsOn) {
  // Commas, tabs, runs of spaces, a comma followed by a space, and '#' after the data.
  const std::string path = WriteText(
      "gnss.txt", "100.0,30.5,114.3,20.0,0.02,0.02,0.04\n100.2\t30.5\t114.3 ,  20.0, 0.02 0.02\t0.04  # end\n");
  const std::vector<GnssFix> f = ReadGnssFile(path);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[1].t, 100.2);
  EXPECT_EQ(f[1].std_ned.z(), 0.04);
}

TEST(GnssFile, ReadsTheThirteenColumnLayoutStdAfterTheVelocity) {
  const std::string path =
      WriteText("gnss13.txt", "10 30.5 114.3 20 1.5 -0.5 0.1 0.011 0.012 0.013 0.1 0.1 0.2\n");
  const std::vector<GnssFix> f = ReadGnssFile(path);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].std_ned, Vec3(0.011, 0.012, 0.013));
  EXPECT_EQ(f[0].position.h, 20.0);
}

TEST(GnssFile, WriteReadRoundTripBelowOneMillimetre) {
  std::vector<GnssFix> in;
  for (int k = 0; k < 50; ++k) {
    GnssFix f;
    f.t = 345600.123456789 + 0.2 * k;
    f.position = {(32.7655346 + 1e-5 * k + 1.234567e-10) * kDeg, (-35.0136362 - 3e-6 * k) * kDeg,
                  457.79 + 0.013 * k};
    f.std_ned = Vec3(0.02 + 1e-4 * k, 0.021, 1e-7 * (k + 1));
    in.push_back(f);
  }
  const std::string path = test::TestTempPath("round.txt");
  WriteGnssFile(path, in);
  const std::vector<GnssFix> out = ReadGnssFile(path);
  ASSERT_EQ(out.size(), in.size());
  const LocalNed ned(in.front().position);
  double worst_m = 0.0;
  for (std::size_t k = 0; k < in.size(); ++k) {
    const double d = (ned.ToNed(out[k].position) - ned.ToNed(in[k].position)).norm();
    worst_m = std::max(worst_m, d);
    EXPECT_LT(d, 1e-6) << k;  // 1 um; the layout's resolution is 0.1 um
    EXPECT_NEAR(out[k].t, in[k].t, 1e-9);
    EXPECT_LT((out[k].std_ned - in[k].std_ned).cwiseAbs().maxCoeff(), 1e-9 * in[k].std_ned.maxCoeff());
  }
  std::printf("GNSS file round trip: largest position error %.3g m\n", worst_m);
}

TEST(GnssFile, WriterRejectsWhatTheReaderWould) {
  GnssFix f;
  f.std_ned = Vec3(0.02, 0.0, 0.04);
  try {
    WriteGnssFile(test::TestTempPath("w.txt"), {f});
    FAIL() << "a zero std was written";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "epoch 1");
    EXPECT_NE(std::string(e.what()).find("column 6 (std_east)"), std::string::npos) << e.what();
  }
}

struct BadCase {
  const char* what;
  std::string second_line;  // after the good first line (line 1)
  const char* expected;     // part of the message
};

TEST(GnssFile, BadInputNamesLineAndColumn) {
  const std::vector<BadCase> cases = {
      {"time repeated", "100.0 30.5 114.3 20.0 0.02 0.02 0.04", "line 2: column 1 (time): not increasing"},
      {"time backwards", "99.0 30.5 114.3 20.0 0.02 0.02 0.04", "line 2: column 1 (time): not increasing"},
      {"std zero", "101 30.5 114.3 20.0 0 0.02 0.04", "line 2: column 5 (std_north): a std must be > 0"},
      {"std negative", "101 30.5 114.3 20.0 0.02 -0.02 0.04", "line 2: column 6 (std_east): a std must be > 0"},
      {"std missing", "101 30.5 114.3 20.0 0.02 0.02", "line 2: expected 7 or 13 columns, got 6"},
      {"std NaN", "101 30.5 114.3 20.0 0.02 0.02 nan", "line 2: column 7 (std_down): non-finite"},
      {"13-col std zero", "101 30.5 114.3 20 0 0 0 0.02 0 0.04 1 1 1", "line 2: column 9 (std_east): a std must be > 0"},
      {"13-col velocity inf", "101 30.5 114.3 20 inf 0 0 0.02 0.02 0.04 1 1 1", "line 2: column 5 (vel_north): non-finite"},
      {"latitude > 90", "101 90.5 114.3 20.0 0.02 0.02 0.04", "line 2: column 2 (lat): outside [-90, 90]"},
      {"latitude < -90", "101 -91 114.3 20.0 0.02 0.02 0.04", "line 2: column 2 (lat): outside [-90, 90]"},
      {"longitude > 180", "101 30.5 180.01 20.0 0.02 0.02 0.04", "line 2: column 3 (lon): outside [-180, 180]"},
      {"longitude < -180", "101 30.5 -200 20.0 0.02 0.02 0.04", "line 2: column 3 (lon): outside [-180, 180]"},
      {"not a number", "101 30.5 114.3 20.0 abc 0.02 0.04", "line 2: column 5 (std_north): not a number: 'abc'"},
      {"not a number, 13 columns", "101 30.5 114.3 20 0 0 0 0.02 x 0.04 1 1 1", "line 2: column 9 (std_east): not a number"},
      {"height inf", "101 30.5 114.3 inf 0.02 0.02 0.04", "line 2: column 4 (height): non-finite"},
      {"time NaN", "nan 30.5 114.3 20.0 0.02 0.02 0.04", "line 2: column 1 (time): non-finite"},
      {"a header is not a comment", "time lat lon h sn se sd", "line 2: column 1 (time): not a number"},
  };
  for (const BadCase& c : cases) {
    const std::string message = ReadError(kGood1 + c.second_line + "\n");
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.what << ": got '" << message << "'";
  }
}

TEST(GnssFile, LimitsAreInclusive) {
  EXPECT_EQ(ReadError("1 90 180 0 1 1 1\n2 -90 -180 0 1 1 1\n"), "");
}

TEST(GnssFile, EmptyOrMissingFileIsAnError) {
  EXPECT_NE(ReadError("# only a comment\n\n").find("no GNSS epoch"), std::string::npos);
  EXPECT_THROW(ReadGnssFile(test::TestTempPath("does_not_exist.txt")), InputError);
}

TEST(GnssFile, SpanCheckNeedsOneEpochInsideTheImuSpan) {
  const std::vector<GnssFix> f = ReadGnssFile(WriteText("gnss.txt", kGood1 + kGood2));
  EXPECT_NO_THROW(CheckGnssSpan(f, 100.2, 200.0, "gnss.txt"));  // the end is inside
  EXPECT_NO_THROW(CheckGnssSpan(f, 0.0, 100.0, "gnss.txt"));
  try {
    CheckGnssSpan(f, 100.3, 200.0, "gnss.txt");
    FAIL() << "no epoch inside, not caught";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "gnss.txt");
    EXPECT_NE(std::string(e.what()).find("no GNSS epoch inside the IMU's span"), std::string::npos);
  }
  EXPECT_THROW(CheckGnssSpan({}, 0.0, 1.0, "gnss.txt"), InputError);
}

}  // namespace
}  // namespace wheelins
