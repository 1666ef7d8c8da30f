// ProgressReporter (wheelins/core/progress.h): when lines and bars are
// written, the ETA, the duration format, and that "off" writes nothing.
#include "wheelins/core/progress.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

namespace wheelins {
namespace {

// A clock the test moves by hand.
struct FakeClock {
  double now = 100.0;
  ProgressReporter::Clock fn() {
    return [this] { return now; };
  }
};

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string line; std::getline(is, line);) out.push_back(line);
  return out;
}

TEST(Progress, LinesEveryTenPercentWithEta) {
  FakeClock clock;
  std::ostringstream os;
  const int total = 1000;
  {
    ProgressReporter p("ekf", total, ProgressReporter::Style::kLines, &os, clock.fn());
    for (int i = 1; i <= total; ++i) {
      clock.now = 100.0 + i * 0.01;  // 10 s for the whole run
      p.Update(i);
    }
    p.Finish();
  }
  const std::vector<std::string> lines = Lines(os.str());
  // 10 %, 20 %, ..., 90 %, then the "done" line (100 % is left to Finish).
  ASSERT_EQ(lines.size(), 10u) << os.str();
  EXPECT_NE(lines[0].find("ekf:  10 % (100 of 1000)"), std::string::npos) << lines[0];
  // At 10 % after 1 s at a constant rate: 9 s to go.
  EXPECT_NE(lines[0].find("ETA 9.0 s"), std::string::npos) << lines[0];
  EXPECT_NE(lines[4].find(" 50 %"), std::string::npos) << lines[4];
  EXPECT_NE(lines[4].find("ETA 5.0 s"), std::string::npos) << lines[4];
  EXPECT_NE(lines.back().find("ekf: done, 1000 in 10 s"), std::string::npos) << lines.back();
}

TEST(Progress, LinesAlsoAfterTheTimeInterval) {
  FakeClock clock;
  std::ostringstream os;
  ProgressReporter::Options options;
  options.line_percent = 50.0;
  options.line_seconds = 5.0;
  ProgressReporter p("batch", 100, ProgressReporter::Style::kLines, &os, options, clock.fn());
  for (int i = 1; i <= 20; ++i) {  // 20 % of the work in 20 s: no 50 % step yet
    clock.now += 1.0;
    p.Update(i);
  }
  const std::vector<std::string> lines = Lines(os.str());
  ASSERT_EQ(lines.size(), 4u) << os.str();  // at 5, 10, 15, 20 s
  EXPECT_NE(lines[0].find("5 %"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("ETA 1 min 35 s"), std::string::npos) << lines[0];
}

TEST(Progress, BarRedrawsInPlaceAndEndsWithNewline) {
  FakeClock clock;
  std::ostringstream os;
  ProgressReporter::Options options;
  options.bar_width = 10;
  ProgressReporter p("car", 200, ProgressReporter::Style::kBar, &os, options, clock.fn());
  for (int i = 1; i <= 200; ++i) {
    clock.now += 0.01;
    p.Update(i);
  }
  p.Finish();
  const std::string s = os.str();
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.front(), '\r');
  EXPECT_EQ(s.back(), '\n');
  EXPECT_EQ(Lines(s).size(), 1u);  // only carriage returns before the end
  // Redrawn at most every 0.2 s over 2 s: about 10 draws plus the final one.
  const auto draws = static_cast<int>(std::count(s.begin(), s.end(), '\r'));
  EXPECT_GE(draws, 5);
  EXPECT_LE(draws, 12);
  EXPECT_NE(s.find("car [#####....."), std::string::npos) << s;
  EXPECT_NE(s.rfind("car [##########] 100 %"), std::string::npos) << s;
}

TEST(Progress, OffWritesNothingAndFinishIsIdempotent) {
  FakeClock clock;
  std::ostringstream off, lines;
  {
    ProgressReporter p("x", 10, ProgressReporter::Style::kOff, &off, clock.fn());
    for (int i = 0; i <= 10; ++i) p.Update(i);
  }
  EXPECT_TRUE(off.str().empty());
  ProgressReporter p("x", 10, ProgressReporter::Style::kLines, &lines, clock.fn());
  p.Finish();
  p.Finish();
  EXPECT_EQ(Lines(lines.str()).size(), 1u);
}

TEST(Progress, FinishReportsTheLastUpdateBetweenChecks) {
  FakeClock clock;
  std::ostringstream os;
  ProgressReporter p("ekf", 1e6, ProgressReporter::Style::kLines, &os, clock.fn());
  p.Update(1);     // checks the clock (the first call)
  p.Update(777);   // below the next check at 0.1 % of the total: not reported
  clock.now += 2.0;
  p.Finish();
  EXPECT_NE(os.str().find("ekf: done, 777 in 2.0 s"), std::string::npos) << os.str();
}

TEST(Progress, UnknownTotalAndOutOfRangeUpdates) {
  FakeClock clock;
  std::ostringstream os;
  ProgressReporter p("calib", 0, ProgressReporter::Style::kLines, &os, clock.fn());
  p.Update(-5);
  clock.now += 31.0;
  p.Update(7);  // only the time interval can trigger a line
  p.Finish();
  const std::vector<std::string> lines = Lines(os.str());
  ASSERT_EQ(lines.size(), 2u) << os.str();
  EXPECT_NE(lines[0].find("calib: 7 done, elapsed 31 s"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("calib: done, 7 in 31 s"), std::string::npos) << lines[1];

  std::ostringstream over;
  ProgressReporter q("q", 10, ProgressReporter::Style::kBar, &over, clock.fn());
  q.Update(25);  // clamped to the total
  q.Finish();
  EXPECT_NE(over.str().find("100 %"), std::string::npos) << over.str();
}

TEST(Progress, FormatDurationAndParseStyle) {
  EXPECT_EQ(ProgressReporter::FormatDuration(0.42), "0.4 s");
  EXPECT_EQ(ProgressReporter::FormatDuration(42.2), "42 s");
  EXPECT_EQ(ProgressReporter::FormatDuration(185.0), "3 min 05 s");
  EXPECT_EQ(ProgressReporter::FormatDuration(2 * 3600.0 + 7 * 60.0), "2 h 07 min");
  EXPECT_EQ(ProgressReporter::FormatDuration(-1.0), "?");
  EXPECT_EQ(ProgressReporter::ParseStyle("bar"), ProgressReporter::Style::kBar);
  EXPECT_EQ(ProgressReporter::ParseStyle("off"), ProgressReporter::Style::kOff);
  EXPECT_THROW(ProgressReporter::ParseStyle("fancy"), std::invalid_argument);
  // A stream other than std::cerr is never a terminal: auto means lines.
  std::ostringstream os;
  ProgressReporter p("x", 1, ProgressReporter::Style::kAuto, &os);
  EXPECT_EQ(p.style(), ProgressReporter::Style::kLines);
}

}  // namespace
}  // namespace wheelins
