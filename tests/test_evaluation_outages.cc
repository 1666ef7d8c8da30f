// GNSS-outage statistics (wheelins/evaluation/outages.h) on a constructed
// case: a straight run at constant speed, an estimate off the truth by a
// constant cross-track offset outside the outages and by an error growing
// linearly inside each. Every expected figure is computed here from the
// construction (the formulas of outages.h), never copied from a run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "wheelins/core/outage_schedule.h"
#include "wheelins/evaluation/score.h"

namespace wheelins {
namespace evaluation {
namespace {

constexpr double kTight = 1e-9;                   // [m], [rad], [-]: round-off only
constexpr double kSpeed = 3.0;                    // [m/s]
constexpr double kDt = 0.5;                       // [s] truth and estimate epochs
constexpr int kRecords = 601;                     // 0 .. 300 s
constexpr double kRouteHeading = 40.0 * kDegToRad;
constexpr double kOffset = 0.2;                   // [m] cross-track error outside
constexpr double kHeadingOffset = 0.5 * kDegToRad; // heading error outside [rad]
constexpr double kPercent = 100.0;

// Outages: one with ends off the epoch grid, one ending on it (the epoch at
// its end is outside: half-open), one beyond the run (skipped).
const std::vector<TimeInterval> kOutages = {{40.2, 70.2}, {100.0, 130.0}, {400.0, 410.0}};
// Growth of the error inside outage k [m/s].
const std::vector<double> kGrowth = {0.05, 0.11, 0.3};

Vec3 Direction() { return Vec3(std::cos(kRouteHeading), std::sin(kRouteHeading), 0.0); }
Vec3 CrossTrack() { return Vec3(-std::sin(kRouteHeading), std::cos(kRouteHeading), 0.0); }

TruthSeries Truth() {
  TruthSeries truth(kRecords);
  for (int i = 0; i < kRecords; ++i) {
    TruthRecord& r = truth[i];
    r.t = i * kDt;
    r.distance = kSpeed * r.t;
    r.p_wheel_n = r.distance * Direction();
    r.p_imu_n = r.p_wheel_n;
    r.v_wheel_n = kSpeed * Direction();
    r.rpy_vehicle = Vec3(0.0, 0.0, kRouteHeading);
    r.rpy_imu = r.rpy_vehicle;
  }
  return truth;
}

// The outage containing t (half-open), or -1.
int OutageOf(double t) {
  for (std::size_t k = 0; k < kOutages.size(); ++k)
    if (t >= kOutages[k].start && t < kOutages[k].end) return static_cast<int>(k);
  return -1;
}

// The constructed horizontal error at t [m].
double ErrorAt(double t) {
  const int k = OutageOf(t);
  return k < 0 ? kOffset : kOffset + kGrowth[k] * (t - kOutages[k].start);
}

Trajectory Estimate(const TruthSeries& truth) {
  Trajectory est;
  for (const TruthRecord& r : truth) {
    TrajectoryPoint p;
    p.t = r.t;
    p.p_n = r.p_wheel_n + ErrorAt(r.t) * CrossTrack();
    const double heading_error = OutageOf(r.t) < 0 ? kHeadingOffset : 0.0;
    p.q_n_x = Quat(Rz(kRouteHeading + heading_error));
    est.push_back(p);
  }
  return est;
}

ScoreOptions Options(AlignmentMode alignment) {
  ScoreOptions o;
  o.alignment = alignment;
  o.score_outages = true;
  o.outages = kOutages;
  return o;
}

// The expected per-outage figures, from the estimate's epochs and the
// construction.
struct Expected {
  double largest = 0.0, end = 0.0, end_t = 0.0, distance = 0.0;
  std::size_t epochs = 0;
};
Expected ExpectedOutage(const Trajectory& est, const TimeInterval& outage) {
  Expected e;
  for (const TrajectoryPoint& p : est) {
    if (p.t < outage.start || p.t >= outage.end) continue;
    e.largest = std::max(e.largest, ErrorAt(p.t));
    e.end = ErrorAt(p.t);
    e.end_t = p.t;
    ++e.epochs;
  }
  e.distance = kSpeed * (outage.end - outage.start);
  return e;
}

TEST(EvaluationOutages, PerOutageAndSummaryFiguresFromTheConstruction) {
  const TruthSeries truth = Truth();
  const Trajectory est = Estimate(truth);
  const Scores s = Score(est, truth, Options(AlignmentMode::kNone));
  ASSERT_TRUE(s.outages_scored);
  const OutageStats& g = s.outages;
  // The third outage lies beyond the run: skipped and listed.
  ASSERT_EQ(g.outages.size(), 2u);
  ASSERT_EQ(g.skipped.size(), 1u);
  EXPECT_EQ(g.skipped[0].start, kOutages[2].start);
  double sum_largest = 0.0, sum2_largest = 0.0, sum2_end = 0.0, sum_distance = 0.0, max = 0.0;
  for (std::size_t k = 0; k < g.outages.size(); ++k) {
    const Expected e = ExpectedOutage(est, kOutages[k]);
    const OutageError& o = g.outages[k];
    EXPECT_EQ(o.epochs, e.epochs) << k;
    EXPECT_NEAR(o.largest, e.largest, kTight) << k;
    EXPECT_NEAR(o.end, e.end, kTight) << k;
    EXPECT_NEAR(o.end_t, e.end_t, kTight) << k;
    EXPECT_NEAR(o.distance, e.distance, 1e-6) << k;
    // The error grows, so the largest is at the end, before the outage's end.
    EXPECT_LT(o.end_t, kOutages[k].end);
    EXPECT_NEAR(o.largest_t, o.end_t, kTight);
    sum_largest += e.largest;
    sum2_largest += e.largest * e.largest;
    sum2_end += e.end * e.end;
    sum_distance += e.distance;
    max = std::max(max, e.largest);
  }
  // Half-open: the epoch at the second outage's end (on the grid) is outside.
  EXPECT_NEAR(g.outages[1].end_t, kOutages[1].end - kDt, kTight);
  const double n = static_cast<double>(g.outages.size());
  EXPECT_NEAR(g.largest_rms, std::sqrt(sum2_largest / n), kTight);
  EXPECT_NEAR(g.largest_max, max, kTight);
  EXPECT_NEAR(g.end_rms, std::sqrt(sum2_end / n), kTight);
  EXPECT_NEAR(g.largest_over_distance, sum_largest / sum_distance, 1e-9);
  EXPECT_NEAR(g.distance, sum_distance, 1e-6);
  // Outside: the constant offsets.
  std::size_t outside = 0;
  for (const TrajectoryPoint& p : est) outside += OutageOf(p.t) < 0 ? 1 : 0;
  EXPECT_EQ(g.outside_epochs, outside);
  EXPECT_NEAR(g.outside_horizontal_rms, kOffset, kTight);
  EXPECT_NEAR(g.outside_heading_rms, kHeadingOffset, kTight);
}

TEST(EvaluationOutages, ScoredWithoutTheAlignment) {
  const TruthSeries truth = Truth();
  const Trajectory est = Estimate(truth);
  const Scores none = Score(est, truth, Options(AlignmentMode::kNone));
  // The paper's start alignment moves the estimate onto the truth's start
  // point and heading: the other figures change, the outage ones do not.
  const Scores start = Score(est, truth, Options(AlignmentMode::kStart));
  EXPECT_GT(std::abs(start.alignment.t.norm()), kOffset / 2);
  EXPECT_GT(std::abs(start.horizontal.rms - none.horizontal.rms), 1e-3);
  EXPECT_NEAR(start.outages.largest_rms, none.outages.largest_rms, kTight);
  EXPECT_NEAR(start.outages.outside_horizontal_rms, kOffset, kTight);
  EXPECT_NEAR(start.outages.outside_heading_rms, kHeadingOffset, kTight);
}

TEST(EvaluationOutages, NoHeadingScoredAndNoOutages) {
  const TruthSeries truth = Truth();
  const Trajectory est = Estimate(truth);
  ScoreOptions o = Options(AlignmentMode::kNone);
  o.score_heading = false;
  o.outages.clear();
  const Scores s = Score(est, truth, o);
  EXPECT_TRUE(s.outages_scored);
  EXPECT_TRUE(s.outages.outages.empty());
  EXPECT_TRUE(std::isnan(s.outages.largest_rms));
  EXPECT_TRUE(std::isnan(s.outages.largest_over_distance));
  EXPECT_TRUE(std::isnan(s.outages.outside_heading_rms));
  // Every epoch is outside: the outside RMS is the whole run's.
  EXPECT_EQ(s.outages.outside_epochs, s.epochs);
  EXPECT_NEAR(s.outages.outside_horizontal_rms, s.horizontal.rms, kTight);
}

TEST(EvaluationOutages, ReportCarriesTheOutageFigures) {
  const TruthSeries truth = Truth();
  const Scores s = Score(Estimate(truth), truth, Options(AlignmentMode::kNone));
  const std::string json = ToJson(s, "run");
  EXPECT_NE(json.find("\"outages\": {\"count\": 2, \"skipped\": 1"), std::string::npos) << json;
  for (const char* key : {"largest_horizontal_rms_m", "end_horizontal_rms_m",
                          "largest_over_distance_pct", "outside_heading_rms_deg", "\"list\": [",
                          "\"skipped_list\": [{\"start_s\": 400"})
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  const std::string header = CsvHeader(true), row = CsvRow(s, "run");
  const auto columns = [](const std::string& line) { return std::count(line.begin(), line.end(), ','); };
  EXPECT_EQ(columns(header), columns(row));
  EXPECT_NE(header.find(",outage_largest_horizontal_rms_m,"), std::string::npos) << header;
  EXPECT_NE(FormatTable(s, "run").find("SKIPPED"), std::string::npos);
  // The percentage is 100 times the fraction.
  const std::string pct = "\"largest_over_distance_pct\": ";
  const double printed = std::stod(json.substr(json.find(pct) + pct.size()));
  EXPECT_NEAR(printed, s.outages.largest_over_distance * kPercent, 1e-6);
}

}  // namespace
}  // namespace evaluation
}  // namespace wheelins
