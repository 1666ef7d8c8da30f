// The GNSS outage schedule and the outage file (wheelins/core/outage_schedule.h).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "support/test_temp_path.h"
#include "wheelins/core/config.h"
#include "wheelins/core/error.h"
#include "wheelins/core/outage_schedule.h"

namespace wheelins {
namespace {

ConfigReader Yaml(const std::string& text) {
  const std::string path = test::TestTempPath("config.yaml");
  std::ofstream(path) << text;
  return ConfigReader::Load(path);
}

TEST(OutageSchedule, PeriodicScheduleFromTheRunStartClippedToTheRun) {
  const ConfigReader gnss = Yaml("outages: {length: 60, period: 180, first: 120}\n");
  const OutageSchedule s = ReadOutageSchedule(gnss, "outages");
  ASSERT_TRUE(s.periodic);
  const std::vector<TimeInterval> o = s.Resolve(1000.0, 1400.0);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_DOUBLE_EQ(o[0].start, 1120.0);
  EXPECT_DOUBLE_EQ(o[0].end, 1180.0);
  EXPECT_DOUBLE_EQ(o[1].start, 1300.0);
  EXPECT_DOUBLE_EQ(o[1].end, 1360.0);
  EXPECT_TRUE(InOutage(o, 1120.0));
  EXPECT_TRUE(InOutage(o, 1179.99));
  EXPECT_FALSE(InOutage(o, 1180.0));  // half-open: the epoch at the end is used
  EXPECT_FALSE(InOutage(o, 1119.99));
  EXPECT_FALSE(InOutage(o, 1250.0));
  // The last outage is cut at the end of the run.
  const std::vector<TimeInterval> cut = s.Resolve(1000.0, 1330.0);
  ASSERT_EQ(cut.size(), 2u);
  EXPECT_DOUBLE_EQ(cut[1].end, 1330.0);
}

TEST(OutageSchedule, CountLimitsTheSchedule) {
  const OutageSchedule s =
      ReadOutageSchedule(Yaml("outages: {length: 10, period: 20, first: 0, count: 2}\n"), "outages");
  EXPECT_EQ(s.Resolve(0.0, 1000.0).size(), 2u);
}

TEST(OutageSchedule, ListIsSortedAndMerged) {
  const OutageSchedule s =
      ReadOutageSchedule(Yaml("outages: [[50, 60], [10, 20], [15, 30]]\n"), "outages");
  const std::vector<TimeInterval> o = s.Resolve(0.0, 100.0);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_DOUBLE_EQ(o[0].start, 10.0);
  EXPECT_DOUBLE_EQ(o[0].end, 30.0);
  EXPECT_DOUBLE_EQ(o[1].start, 50.0);
}

TEST(OutageSchedule, AbsentKeyMeansNoOutages) {
  const OutageSchedule s = ReadOutageSchedule(Yaml("path: x\n"), "outages");
  EXPECT_TRUE(s.empty());
  EXPECT_TRUE(s.Resolve(0.0, 10.0).empty());
}

TEST(OutageSchedule, BadValuesNameTheKey) {
  const auto message = [](const std::string& text) {
    try {
      ReadOutageSchedule(Yaml(text), "outages");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("outages: {length: 60, period: 50}\n").find("outages.period"),
            std::string::npos);
  EXPECT_NE(message("outages: {length: 60, period: 180, firts: 3}\n").find("firts"),
            std::string::npos);
  EXPECT_NE(message("outages: [[10, 5]]\n").find("end must be after start"), std::string::npos);
  EXPECT_NE(message("outages: [[10, 5, 3]]\n").find("row 0"), std::string::npos);
  EXPECT_NE(message("outages: 7\n").find("outages"), std::string::npos);
}

TEST(OutageFile, RoundTripsAndRejectsOverlap) {
  const std::string path = test::TestTempPath("outages.txt");
  const std::vector<TimeInterval> in{{1.5, 2.5}, {10.0, 70.25}};
  WriteOutageFile(path, in);
  const std::vector<TimeInterval> out = ReadOutageFile(path);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(out[1].end, 70.25);
  std::ofstream(path) << "# x\n1 5\n4 6\n";
  try {
    ReadOutageFile(path);
    FAIL() << "overlap accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos);
  }
  std::ofstream(path) << "1 5\n7 x\n";
  try {
    ReadOutageFile(path);
    FAIL() << "a field that is not a number accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("end"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace wheelins
